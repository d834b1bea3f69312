"""Feature keys and names shared by the env, the recorder and the policy (one place, no literals)."""

from lerobot.utils.constants import ACTION, OBS_IMAGES, OBS_STATE

# Defined with the rest of the world's facts; re-exported for the CLIs and scripts that import them here.
from lerobot_ghcbc.world import ACTION_SPACES, TASKS

# LeRobot keys (after lerobot.envs.utils.preprocess_observation maps the env's dict).
OBS_EE_POSE = "observation.ee_pose"
WRIST_CAMERA = "wrist"
OBS_WRIST_IMAGE = f"{OBS_IMAGES}.{WRIST_CAMERA}"

# Per-frame GHCBC annotations written by the recorder / `lerobot-ghcbc-annotate`. They are
# `observation.*` features so that LeRobot's stock batch <-> transition converters carry them to
# the processors; LeRobot therefore also lists them among a policy's input features and, with an
# observation window, loads them windowed: `lerobot_ghcbc.policy` reads them as annotations (current
# frame, references normalised with their pose's statistics, the counter never), never as inputs.
OBS_GHCBC = "observation.ghcbc"
REFERENCE_STATE = f"{OBS_GHCBC}.reference_state"  # a_ref: joint pose at the last gripper toggle
REFERENCE_EE_POSE = f"{OBS_GHCBC}.reference_ee_pose"  # p_ref: EE pose at the last gripper toggle
STEPS_SINCE_TOGGLE = f"{OBS_GHCBC}.steps_since_toggle"  # t - tau(t) - 1 (history length before capping at k)
ANNOTATION_KEYS = (REFERENCE_STATE, REFERENCE_EE_POSE, STEPS_SINCE_TOGGLE)
# The same annotations as datasets and checkpoints before the rename (plugin 0.1.0) spelt them:
# old key -> new key. `lerobot-ghcbc-annotate --root OLD --output-root NEW` converts such a dataset.
LEGACY_ANNOTATION_KEYS = {
    "ghcbc.reference_state": REFERENCE_STATE,
    "ghcbc.reference_ee_pose": REFERENCE_EE_POSE,
    "ghcbc.steps_since_toggle": STEPS_SINCE_TOGGLE,
}

# Side files of our datasets (LeRobot ignores unknown meta files).
RECORDING_INFO = "meta/ghcbc_recording.json"  # the recorder's provenance: task, seeds, image size, ...
ANNOTATION_INFO = "meta/ghcbc_annotations.json"  # how the annotations were segmented (thresholds)

# The Sawyer simulation.
ENV_TYPE = "ghcbc_sawyer"
GYM_NAMESPACE = "lerobot_ghcbc"

__all__ = [
    "ACTION",
    "ACTION_SPACES",
    "ANNOTATION_INFO",
    "ANNOTATION_KEYS",
    "ENV_TYPE",
    "GYM_NAMESPACE",
    "LEGACY_ANNOTATION_KEYS",
    "OBS_EE_POSE",
    "OBS_GHCBC",
    "OBS_IMAGES",
    "OBS_STATE",
    "OBS_WRIST_IMAGE",
    "RECORDING_INFO",
    "REFERENCE_EE_POSE",
    "REFERENCE_STATE",
    "STEPS_SINCE_TOGGLE",
    "TASKS",
    "WRIST_CAMERA",
]
