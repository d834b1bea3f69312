"""lerobot-ghcbc: GHCBC as a LeRobot policy plugin, plus a MuJoCo Sawyer simulation.

Importing this package registers, without importing mujoco, the simulator or the policy:
- the env config ``ghcbc_sawyer`` (``--env.type=ghcbc_sawyer``),
- the gymnasium ids ``lerobot_ghcbc/<task>-v0`` (lazy entry points).

The policy config ``ghcbc`` (``--policy.type=ghcbc``) registers when
``lerobot_ghcbc.policy.configuration_ghcbc`` is imported: LeRobot's plugin discovery does that
through ``lerobot_policy_ghcbc``; ``lerobot_ghcbc.GHCBCConfig`` imports it on first access.
"""

from typing import Any

import lerobot_ghcbc.envs  # noqa: F401  (registers the env config and the gym ids)

__all__ = ["GHCBCConfig", "__version__"]
__version__ = "0.2.0"


def __getattr__(name: str) -> Any:
    # Lazy, so that importing the env side never imports the policy (PEP 562).
    if name == "GHCBCConfig":
        from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig

        return GHCBCConfig
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
