"""Synthetic LeRobotDatasets laid out like other LeRobot robots' recordings, built with LeRobot's own
API (`hw_to_dataset_features` from a robot's feature dict, `build_dataset_frame` from what the
robot returns, `LeRobotDataset.create`, video storage), no GHCBC annotations.

- ``so101``: LeRobot's SO-101 follower as `lerobot-record` writes it: `observation.state` and `action`
  named ``shoulder_pan.pos`` ... ``gripper.pos`` (joints in degrees, the gripper last in 0-100, 0 =
  closed as calibrated: it rises to ~35 to open), two cameras `observation.images.front` /
  `observation.images.wrist`, 30 fps, no EE pose. The action is the leader arm's joint targets.
- ``eef_pose``: a single 6-joint arm whose gripper is channel 0 of every vector, with its EE pose under
  another name, `observation.eef_pose` (gripper, xyz, quaternion), and EE-pose targets as actions
  (gripper command in [0, 1]); one camera `observation.images.wrist`.
- ``metaworld``: as LeRobot's Meta-World datasets: `observation.state` = hand xyz + gripper opening,
  `observation.image`, action = xyz deltas + gripper effort in [-1, 1], unnamed channels.

Each episode opens and closes the gripper (a pick and a place), so it has toggles to segment at.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

SO101_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll", "gripper")
SO101_OPEN, SO101_CLOSED = 35.0, 2.0  # gripper.pos, 0-100 after LeRobot's calibration


@dataclass(frozen=True)
class Layout:
    name: str
    repo_id: str
    fps: int
    robot_type: str
    image_shape: tuple[int, int, int]
    cameras: tuple[str, ...]  # the robot's camera names (observation.images.<cam>), or ("image",)
    # What a user must tell the annotator for this layout (the rest it finds by itself; the SO-101's
    # thresholds are read off the annotator's own suggestion by the tests, as a user would).
    annotate_args: tuple[str, ...] = ()
    gripper_index: int = 0
    action_dim: int = 0


LAYOUTS: dict[str, Layout] = {
    "so101": Layout(
        name="so101",
        repo_id="local/so101_pick_place",
        fps=30,
        robot_type="so101_follower",
        image_shape=(64, 80, 3),
        cameras=("front", "wrist"),
        # gripper.pos is 0-100, not [0, 1]: the annotator asks for thresholds in those units (and
        # suggests 60 % / 40 % of the command's span); the gripper channel is found by its name.
        gripper_index=5,
        action_dim=6,
    ),
    "eef_pose": Layout(
        name="eef_pose",
        repo_id="local/eef_pose_arm",
        fps=15,
        robot_type="generic_arm",
        image_shape=(64, 80, 3),
        cameras=("wrist",),
        annotate_args=("--ee-pose-key", "observation.eef_pose"),
        gripper_index=0,
        action_dim=8,
    ),
    "metaworld": Layout(
        name="metaworld",
        repo_id="local/metaworld_like",
        fps=80,
        robot_type="sawyer",
        image_shape=(64, 80, 3),
        cameras=("image",),
        # Unnamed channels: the gripper index is asked for; effort in [-1, 1]: so are the thresholds.
        annotate_args=(
            *("--ee-pose-key", "observation.state", "--gripper-index", "3"),
            *("--gripper-close-threshold", "0.2", "--gripper-open-threshold", "-0.2"),
        ),
        gripper_index=3,
        action_dim=4,
    ),
}


def _gripper_profile(n: int, closed: float, opened: float, rng: np.random.Generator) -> np.ndarray:
    """Rest closed, open to approach, close on the object, open to release: three toggles."""
    t_open, t_grasp, t_release = int(0.1 * n), int(0.45 * n), int(0.8 * n)
    g = np.full(n, closed, dtype=np.float64)
    g[t_open:t_grasp] = opened
    g[t_release:] = opened
    return (g + rng.normal(0.0, 0.01 * abs(opened - closed), n)).astype(np.float32)


def _image(shape: tuple[int, int, int], t: int, n: int, seed: int, camera: int) -> np.ndarray:
    """An HWC uint8 frame: a gradient with a square that moves over the episode (as the arm would)."""
    h, w, _ = shape
    img = np.zeros(shape, dtype=np.uint8)
    img[..., 0] = np.linspace(40, 200, w, dtype=np.uint8)[None, :]
    img[..., 1] = np.linspace(30, 120, h, dtype=np.uint8)[:, None]
    img[..., 2] = (50 * camera + 17 * seed) % 256
    y = int((h - 12) * t / max(n - 1, 1))
    x = int((w - 12) * ((t * (seed + 1)) % n) / n)
    img[y : y + 12, x : x + 12] = (255, 255 - 60 * camera, 40)
    return img


def robot_features(layout: Layout) -> tuple[dict, dict]:
    """(observation features, action features) as the robot reports them: name -> float or (H, W, C)."""
    cams = {cam: layout.image_shape for cam in layout.cameras if layout.name != "metaworld"}
    if layout.name == "so101":
        motors = {f"{j}.pos": float for j in SO101_JOINTS}
        return {**motors, **cams}, dict(motors)
    raise ValueError(f"{layout.name} is not a robot layout")


def dataset_features(layout: Layout, use_videos: bool = True) -> dict:
    """The dataset's `features`, built the way `lerobot-record` builds them for the SO-101."""
    from lerobot.utils.feature_utils import combine_feature_dicts, hw_to_dataset_features

    video = "video" if use_videos else "image"
    camera = {"dtype": video, "shape": layout.image_shape, "names": ["height", "width", "channels"]}
    if layout.name == "so101":
        obs, act = robot_features(layout)
        return combine_feature_dicts(
            hw_to_dataset_features(act, "action", use_videos),
            hw_to_dataset_features(obs, "observation", use_videos),
        )
    if layout.name == "eef_pose":
        pose_names = ["gripper", "x", "y", "z", "qx", "qy", "qz", "qw"]
        return {
            "observation.images.wrist": camera,
            "observation.state": {
                "dtype": "float32",
                "shape": (7,),
                "names": ["gripper", *(f"joint_{i}" for i in range(1, 7))],
            },
            "observation.eef_pose": {"dtype": "float32", "shape": (8,), "names": pose_names},
            "action": {"dtype": "float32", "shape": (8,), "names": [f"target_{n}" for n in pose_names]},
        }
    if layout.name == "metaworld":
        return {
            "observation.image": camera,
            "observation.state": {"dtype": "float32", "shape": (4,), "names": None},
            "action": {"dtype": "float32", "shape": (4,), "names": None},
        }
    raise ValueError(layout.name)


def episode_frames(layout: Layout, seed: int, n: int):
    """The frames of one synthetic episode: (robot observation dict or None, dataset frame) per step."""
    from lerobot.utils.feature_utils import build_dataset_frame

    rng = np.random.default_rng(seed)
    features = dataset_features(layout)
    phase = np.linspace(0.0, 1.0, n)
    for t in range(n):
        images = {cam: _image(layout.image_shape, t, n, seed, i) for i, cam in enumerate(layout.cameras)}
        if layout.name == "so101":
            # Leader targets in degrees (a smooth reach), follower one step behind.
            targets = 30.0 * np.sin(np.pi * phase[t] + np.arange(5) + seed) + rng.normal(0, 0.2, 5)
            grip = _gripper_profile(n, SO101_CLOSED, SO101_OPEN, np.random.default_rng(seed))
            action = {f"{j}.pos": float(v) for j, v in zip(SO101_JOINTS[:5], targets, strict=True)}
            action["gripper.pos"] = float(grip[t])
            previous = grip[max(t - 1, 0)]
            observation = {k: v - 0.5 for k, v in action.items()}
            observation["gripper.pos"] = float(max(previous, 8.0) if t > 0.45 * n else previous)
            observation.update(images)
            frame = {
                **build_dataset_frame(features, observation, "observation"),
                **build_dataset_frame(features, action, "action"),
            }
            yield observation, frame
            continue
        if layout.name == "eef_pose":
            grip = _gripper_profile(n, 0.0, 1.0, np.random.default_rng(seed))
            xyz = np.array([0.4 + 0.1 * phase[t], 0.05 * np.sin(3 * phase[t] + seed), 0.3 - 0.1 * phase[t]])
            quat = np.array([0.0, 1.0, 0.0, 0.0]) + rng.normal(0, 0.01, 4)
            quat /= np.linalg.norm(quat)
            closed = 1.0 - float(grip[t])  # 1 = open here, so the state's channel counts closure
            yield (
                None,
                {
                    "observation.images.wrist": images["wrist"],
                    "observation.state": np.array([closed, *np.sin(phase[t] + np.arange(6))], np.float32),
                    "observation.eef_pose": np.array([closed, *xyz, *quat], np.float32),
                    "action": np.array([grip[t], *(xyz + 0.01), *quat], np.float32),
                },
            )
            continue
        effort = _gripper_profile(n, -1.0, 1.0, np.random.default_rng(seed))  # Meta-World: -1 open, 1 close
        hand = np.array([0.1 * np.cos(phase[t] + seed), 0.6 + 0.1 * phase[t], 0.2 - 0.1 * phase[t]])
        yield (
            None,
            {
                "observation.image": images["image"],
                "observation.state": np.array([*hand, 0.5 - 0.5 * effort[t]], np.float32),
                "action": np.array([*rng.normal(0, 0.3, 3), effort[t]], np.float32).clip(-1, 1),
            },
        )


def make_dataset(layout: Layout, root: Path, episodes: int = 3, frames: int = 40):
    """Write `episodes` synthetic episodes of ``layout`` to ``root`` (video storage) and return the
    loaded `LeRobotDataset`."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset.create(
        layout.repo_id,
        fps=layout.fps,
        features=dataset_features(layout),
        root=root,
        robot_type=layout.robot_type,
        use_videos=True,
    )
    for ep in range(episodes):
        for _, frame in episode_frames(layout, seed=ep, n=frames):
            ds.add_frame({**frame, "task": "pick up the cube and place it in the bowl"})
        ds.save_episode()
    ds.finalize()
    return LeRobotDataset(layout.repo_id, root=root, video_backend="pyav")
