"""LeRobotDataset feature specs of the Sawyer demonstrations and the GHCBC per-frame annotations."""

import numpy as np

from lerobot_ghcbc.constants import (
    ACTION,
    ACTION_SPACES,
    OBS_EE_POSE,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.policy.pose_vectors import segment_annotations

JOINT_NAMES = tuple(f"right_j{i}" for i in range(7))
STATE_NAMES = [*JOINT_NAMES, "gripper"]
EE_POSE_NAMES = ["x", "y", "z", "qx", "qy", "qz", "qw", "gripper"]
WRIST_SHAPE = (120, 160, 3)
# Channel 7 of both action spaces is the gripper command (0 open, 1 closed).
GRIPPER_ACTION_INDEX = 7


def annotation_features(state_dim: int = 8, ee_pose_dim: int | None = 8) -> dict[str, dict]:
    """Feature specs of the GHCBC annotations (see `lerobot_ghcbc.policy.pose_vectors`)."""
    features = {
        REFERENCE_STATE: {"dtype": "float32", "shape": (state_dim,), "names": None},
        STEPS_SINCE_TOGGLE: {"dtype": "float32", "shape": (1,), "names": None},
    }
    if ee_pose_dim is not None:
        features[REFERENCE_EE_POSE] = {"dtype": "float32", "shape": (ee_pose_dim,), "names": None}
    return features


def sawyer_features(action_space: str, use_videos: bool = True) -> dict[str, dict]:
    """All features of a recorded Sawyer demonstration dataset for `action_space` ("ee_pose" | "joint")."""
    if action_space not in ACTION_SPACES:
        raise ValueError(f"Unknown action space {action_space!r}; choose one of {ACTION_SPACES}")
    action_names = (
        [*JOINT_NAMES, "gripper_cmd"] if action_space == "joint" else [*EE_POSE_NAMES[:7], "gripper_cmd"]
    )
    return {
        OBS_WRIST_IMAGE: {
            "dtype": "video" if use_videos else "image",
            "shape": WRIST_SHAPE,
            "names": ["height", "width", "channels"],
        },
        OBS_STATE: {"dtype": "float32", "shape": (8,), "names": STATE_NAMES},
        OBS_EE_POSE: {"dtype": "float32", "shape": (8,), "names": EE_POSE_NAMES},
        ACTION: {"dtype": "float32", "shape": (8,), "names": action_names},
        **annotation_features(),
    }


def annotate_episode(
    action: np.ndarray,
    state: np.ndarray,
    ee_pose: np.ndarray | None,
    gripper_index: int = GRIPPER_ACTION_INDEX,
) -> dict[str, np.ndarray]:
    """GHCBC annotations of one episode: (T, A) actions, (T, S) states, (T, P) EE poses or None.

    The one place the recorder and `lerobot-ghcbc-annotate` turn an episode into annotations, so both
    produce the same values; the segmentation rule itself lives in the policy package.
    """
    out = segment_annotations(action[:, gripper_index], state, ee_pose)
    return {key: np.asarray(value, dtype=np.float32) for key, value in out.items()}
