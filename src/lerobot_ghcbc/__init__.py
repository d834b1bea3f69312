"""lerobot-ghcbc: GHCBC as a LeRobot policy plugin, plus a MuJoCo Sawyer simulation.

Importing this package registers, without importing mujoco or the simulator:
- the policy config ``ghcbc`` (``--policy.type=ghcbc``),
- the env config ``ghcbc_sawyer`` (``--env.type=ghcbc_sawyer``),
- the gymnasium ids ``lerobot_ghcbc/<task>-v0`` (lazy entry points).
"""

from lerobot_ghcbc.envs import register as _register_envs
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig

__all__ = ["GHCBCConfig", "__version__"]
__version__ = "0.1.0"

_register_envs()
