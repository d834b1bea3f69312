"""The Sawyer simulation: importing this package registers the gym ids and the LeRobot env config.

Both registrations are MuJoCo-free (string entry points, a dataclass); MuJoCo (the ``sim`` extra)
is imported only when an env is made. Nothing here imports the policy.
"""

from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig  # registers --env.type=ghcbc_sawyer
from lerobot_ghcbc.envs.registration import ENTRY_POINT, gym_id, register_gym_ids

register_gym_ids()

__all__ = ["ENTRY_POINT", "SawyerEnvConfig", "gym_id", "register_gym_ids"]
