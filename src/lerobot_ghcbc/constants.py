"""Feature keys and names shared by the env, the recorder and the policy (one place, no literals)."""

from lerobot.utils.constants import ACTION, OBS_IMAGES, OBS_STATE

# Defined with the rest of the world's facts; re-exported for the CLIs and scripts that import them here.
from lerobot_ghcbc.world import ACTION_SPACES, TASKS

# LeRobot keys (after lerobot.envs.utils.preprocess_observation maps the env's dict).
OBS_EE_POSE = "observation.ee_pose"
WRIST_CAMERA = "wrist"
OBS_WRIST_IMAGE = f"{OBS_IMAGES}.{WRIST_CAMERA}"

# Per-frame GHCBC annotations written by the recorder / `lerobot-ghcbc-annotate`. They are not
# `observation.*` keys on purpose: LeRobot would otherwise treat them as policy inputs and load
# them with the observation history window.
REFERENCE_STATE = "ghcbc.reference_state"  # a_ref: joint pose at the last gripper toggle
REFERENCE_EE_POSE = "ghcbc.reference_ee_pose"  # p_ref: EE pose at the last gripper toggle
STEPS_SINCE_TOGGLE = "ghcbc.steps_since_toggle"  # t - tau(t) - 1 (history length before capping at k)

# The Sawyer simulation.
ENV_TYPE = "ghcbc_sawyer"
GYM_NAMESPACE = "lerobot_ghcbc"

__all__ = [
    "ACTION",
    "ACTION_SPACES",
    "ENV_TYPE",
    "GYM_NAMESPACE",
    "OBS_EE_POSE",
    "OBS_IMAGES",
    "OBS_STATE",
    "OBS_WRIST_IMAGE",
    "REFERENCE_EE_POSE",
    "REFERENCE_STATE",
    "STEPS_SINCE_TOGGLE",
    "TASKS",
    "WRIST_CAMERA",
]
