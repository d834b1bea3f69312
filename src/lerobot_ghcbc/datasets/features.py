"""LeRobotDataset feature specs of the Sawyer demonstrations and the GHCBC per-frame annotations."""

import numpy as np

from lerobot_ghcbc.constants import (
    ACTION,
    OBS_EE_POSE,
    OBS_IMAGES,
    OBS_STATE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.segments import DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD, segment_annotations
from lerobot_ghcbc.segments import (
    write_annotation_info as write_annotation_info,  # the recorder's and annotator's
)
from lerobot_ghcbc.world import (
    ACTION_DIM,
    ACTION_NAMES,
    ACTION_SPACES,
    DEFAULT_CAMERAS,
    EE_POSE_DIM,
    EE_POSE_NAMES,
    GRIPPER_INDEX,
    STATE_DIM,
    STATE_NAMES,
    WRIST_IMAGE_SIZE,
    check_choice,
)


def annotation_features(state_dim: int = STATE_DIM, ee_pose_dim: int | None = EE_POSE_DIM) -> dict[str, dict]:
    """Feature specs of the GHCBC annotations (see `lerobot_ghcbc.segments`)."""
    features = {
        REFERENCE_STATE: {"dtype": "float32", "shape": (state_dim,), "names": None},
        STEPS_SINCE_TOGGLE: {"dtype": "float32", "shape": (1,), "names": None},
    }
    if ee_pose_dim is not None:
        features[REFERENCE_EE_POSE] = {"dtype": "float32", "shape": (ee_pose_dim,), "names": None}
    return features


def sawyer_features(
    action_space: str,
    use_videos: bool = True,
    image_size: tuple[int, int] = WRIST_IMAGE_SIZE,
    cameras: tuple[str, ...] = DEFAULT_CAMERAS,
) -> dict[str, dict]:
    """All features of a recorded Sawyer demonstration dataset for `action_space` ("ee_pose" | "joint"),
    with frames of `image_size` (height, width) from each of `cameras` (`observation.images.<name>`)."""
    check_choice("action_space", action_space, ACTION_SPACES)
    image = {"dtype": "video" if use_videos else "image", "shape": (*image_size, 3)}
    return {
        **{f"{OBS_IMAGES}.{name}": {**image, "names": ["height", "width", "channels"]} for name in cameras},
        OBS_STATE: {"dtype": "float32", "shape": (STATE_DIM,), "names": list(STATE_NAMES)},
        OBS_EE_POSE: {"dtype": "float32", "shape": (EE_POSE_DIM,), "names": list(EE_POSE_NAMES)},
        ACTION: {"dtype": "float32", "shape": (ACTION_DIM,), "names": list(ACTION_NAMES[action_space])},
        **annotation_features(),
    }


def annotate_episode(
    action: np.ndarray,
    state: np.ndarray,
    ee_pose: np.ndarray | None,
    gripper_index: int = GRIPPER_INDEX,
    thresholds: tuple[float, float] = (DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD),
) -> dict[str, np.ndarray]:
    """GHCBC annotations of one episode: (T, A) actions, (T, S) states, (T, P) EE poses or None,
    segmented at the gripper toggles of the (close, open) ``thresholds``.

    The one place the recorder and `lerobot-ghcbc-annotate` turn an episode into annotations, so both
    produce the same values; the segmentation rule itself is `lerobot_ghcbc.segments`, shared with the policy.
    """
    out = segment_annotations(action[:, gripper_index], state, ee_pose, *thresholds)
    return {key: np.asarray(value, dtype=np.float32) for key, value in out.items()}
