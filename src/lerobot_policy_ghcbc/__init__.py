"""Discovery shim: LeRobot imports the distribution name `lerobot_policy_ghcbc` at CLI start-up.

Importing it registers everything the CLIs need: the policy config ``ghcbc``, the processor steps
that checkpoints' ``policy_preprocessor.json`` name (today's and older ones') and, through
``lerobot_ghcbc``, the env config ``ghcbc_sawyer`` and the gym ids.
"""

from lerobot_ghcbc import __version__
from lerobot_ghcbc.datasets.video import quiet_torchcodec_fallback
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig  # registers --policy.type=ghcbc
from lerobot_ghcbc.policy.legacy_steps import ReferencePoseNormalizerStep  # noqa: F401  (old checkpoints)
from lerobot_ghcbc.policy.processor_ghcbc import SplitReferencesStep, StackReferencesStep  # noqa: F401

quiet_torchcodec_fallback()  # LeRobot imports plugins before it picks a default decoder

__all__ = ["GHCBCConfig", "__version__"]
