"""`lerobot-ghcbc-record`: record scripted-expert demonstrations of a Sawyer task into a LeRobotDataset (v3.0).

Each episode runs in memory first (expert in the EE-pose action space, IK inside the env); only
successful ones are written. The EE-pose and joint datasets of the same seeds hold the same
trajectories: the joint recorder stores the joint targets the env applied (`info["joint_action"]`).
The dataset is written to a hidden sibling of `--root` and renamed into place only when complete.
"""

import argparse
import itertools
import json
import logging
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from lerobot_ghcbc.constants import (
    ACTION,
    ACTION_SPACES,
    OBS_EE_POSE,
    OBS_IMAGES,
    OBS_STATE,
    RECORDING_INFO,
    TASKS,
    WRIST_CAMERA,
)
from lerobot_ghcbc.datasets.features import annotate_episode, sawyer_features, write_annotation_info
from lerobot_ghcbc.datasets.storage import (
    DatasetExistsError,
    atomic_output_dir,
    check_output_root,
    dir_size_bytes,
    no_per_episode_bars,
    raise_on_sigterm,
)
from lerobot_ghcbc.datasets.video import quiet_libav
from lerobot_ghcbc.envs.perturbations import check_image_size
from lerobot_ghcbc.errors import HelpFormatter, fail
from lerobot_ghcbc.experts.rollout import rollout
from lerobot_ghcbc.segments import DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD
from lerobot_ghcbc.world import (
    CAMERAS,
    DEFAULT_CAMERAS,
    GRIPPER_INDEX,
    WRIST_IMAGE_SIZE,
    check_choice,
    parse_cameras,
)

IMAGE_MODES = ("video", "png")
# AV1 (LeRobot's default codec) through PyAV: available offline here and ~10x smaller than PNG.
DEFAULT_VCODEC = "libsvtav1"


@dataclass
class Episode:
    """One expert rollout: per-step observations and the actions taken from them (T steps)."""

    seed: int
    task: str
    images: dict[str, list[np.ndarray]] = field(default_factory=dict)  # camera -> (120, 160, 3) uint8 each
    state: list[np.ndarray] = field(default_factory=list)  # (8,) joints + gripper
    ee_pose: list[np.ndarray] = field(default_factory=list)  # (8,) xyz + quat xyzw + gripper
    ee_action: list[np.ndarray] = field(default_factory=list)  # (8,) commanded EE pose + gripper
    joint_action: list[np.ndarray] = field(default_factory=list)  # (8,) applied joint targets + gripper
    success: bool = False

    def __len__(self) -> int:
        return len(self.state)

    @property
    def wrist(self) -> list[np.ndarray]:
        """The wrist camera's frames."""
        return self.images.get(WRIST_CAMERA, [])


def make_env(
    task: str,
    action_space: str = "ee_pose",
    lighting: str = "default",
    image_size: tuple[int, int] = WRIST_IMAGE_SIZE,
    episode_length: int | None = None,
    cameras: tuple[str, ...] = DEFAULT_CAMERAS,
):
    from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

    return SawyerEnv(
        task=task,
        action_space=action_space,
        lighting=lighting,
        render_mode="rgb_array",
        image_size=image_size,
        max_episode_steps=episode_length,
        cameras=cameras,
    )


def run_expert_episode(env, expert, seed: int) -> Episode:
    """Roll the expert out from `env.reset(seed=seed)` until success or the env's step limit."""
    episode = Episode(seed=seed, task="")
    for step in rollout(env, expert, seed):
        for name, image in step.obs["pixels"].items():
            episode.images.setdefault(name, []).append(image)
        episode.state.append(step.obs["agent_pos"])
        episode.ee_pose.append(step.obs["ee_pose"])
        episode.ee_action.append(step.action)
        episode.joint_action.append(np.asarray(step.info["joint_action"], dtype=np.float32))
    episode.task = env.unwrapped.task_description  # set by the reset inside `rollout`
    episode.success = bool(step.info["is_success"])
    return episode


def episode_frames(episode: Episode, action_space: str) -> list[dict]:
    """The frames `LeRobotDataset.add_frame` takes, annotations included."""
    actions = np.stack(episode.joint_action if action_space == "joint" else episode.ee_action)
    state, ee_pose = np.stack(episode.state), np.stack(episode.ee_pose)
    annotations = annotate_episode(actions, state, ee_pose)
    return [
        {
            **{f"{OBS_IMAGES}.{name}": frames[t] for name, frames in episode.images.items()},
            OBS_STATE: state[t],
            OBS_EE_POSE: ee_pose[t],
            ACTION: actions[t],
            **{key: value[t] for key, value in annotations.items()},
            "task": episode.task,
        }
        for t in range(len(episode))
    ]


@dataclass
class RecordConfig:
    task: str
    root: Path
    num_episodes: int = 50
    action_space: str = "ee_pose"
    repo_id: str | None = None
    seed: int = 0
    images: str = "video"
    vcodec: str = DEFAULT_VCODEC
    overwrite: bool = False
    push_to_hub: bool = False
    max_seed_tries: int | None = None  # default: 2 x num_episodes + 10
    progress: bool = True
    image_size: tuple[int, int] = WRIST_IMAGE_SIZE  # (height, width) of every camera's frames
    cameras: tuple[str, ...] = DEFAULT_CAMERAS  # env cameras, each -> observation.images.<name>
    episode_length: int | None = None  # env step limit while recording; None: the task's default
    carry_height: float | None = None  # sort expert's carry height (m); None: its default

    def __post_init__(self) -> None:
        check_choice("--task", self.task, TASKS)
        check_choice("--action-space", self.action_space, ACTION_SPACES)
        check_choice("--images", self.images, IMAGE_MODES)
        if self.num_episodes <= 0:
            raise ValueError(f"--num-episodes must be positive (>= 1), got {self.num_episodes}")
        if self.seed < 0:
            raise ValueError(f"--seed must be >= 0, got {self.seed}")
        if self.images == "video" and not _is_video_encoder(self.vcodec):
            # Checked here: LeRobot would only fail when encoding the first episode.
            raise ValueError(
                f"--vcodec {self.vcodec!r} is not a video encoder of this PyAV build; use e.g. {DEFAULT_VCODEC}"
            )
        self.image_size = check_image_size(self.image_size, "--image-size")
        self.cameras = parse_cameras("--cameras", self.cameras)
        if self.episode_length is not None and self.episode_length < 1:
            raise ValueError(f"--episode-length must be >= 1 env steps, got {self.episode_length}")
        if self.carry_height is not None:
            from lerobot_ghcbc.experts import make_expert

            try:
                make_expert(self.task, **self.expert_options)
            except ValueError as e:
                raise ValueError(f"--carry-height {self.carry_height}: {e}") from None
        self.root = Path(self.root)
        if self.repo_id is None:
            self.repo_id = f"local/ghcbc_sawyer_{self.task}_{self.action_space}"
        if self.max_seed_tries is None:
            self.max_seed_tries = 2 * self.num_episodes + 10

    @property
    def expert_options(self) -> dict[str, float]:
        return {} if self.carry_height is None else {"carry_height": self.carry_height}


def _is_video_encoder(name: str) -> bool:
    import av

    try:
        return av.codec.Codec(name, "w").type == "video"
    except ValueError:  # av's UnknownCodecError
        return False


def record(cfg: RecordConfig) -> dict:
    """Record `cfg.num_episodes` successful expert episodes into `cfg.root`; returns the summary."""
    from lerobot.configs import RGBEncoderConfig
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    check_output_root(cfg.root, cfg.overwrite)  # fail before building the env
    from lerobot_ghcbc.experts import make_expert

    env = make_env(
        cfg.task, image_size=cfg.image_size, episode_length=cfg.episode_length, cameras=cfg.cameras
    )
    expert = make_expert(cfg.task, **cfg.expert_options)
    fps = round(1.0 / env.unwrapped.control_dt)
    use_videos = cfg.images == "video"
    start = time.perf_counter()
    kept, failed, frames = [], [], 0
    with atomic_output_dir(cfg.root, cfg.overwrite) as staging, no_per_episode_bars(), quiet_libav():
        dataset = LeRobotDataset.create(
            repo_id=cfg.repo_id,
            fps=fps,
            features=sawyer_features(
                cfg.action_space, use_videos=use_videos, image_size=cfg.image_size, cameras=cfg.cameras
            ),
            root=staging,
            robot_type="sawyer",
            use_videos=use_videos,
            video_backend="pyav",  # torchcodec needs system FFmpeg libraries
            rgb_encoder=RGBEncoderConfig(vcodec=cfg.vcodec) if use_videos else None,
        )
        try:
            bar = tqdm(total=cfg.num_episodes, unit="ep", desc=f"record {cfg.task}", disable=not cfg.progress)
            for seed in itertools.count(cfg.seed):
                if len(kept) == cfg.num_episodes:
                    break
                if len(kept) + len(failed) >= cfg.max_seed_tries:
                    raise RuntimeError(
                        f"The {cfg.task} expert succeeded on only {len(kept)} of {cfg.max_seed_tries} seeds "
                        f"(from {cfg.seed}); failed seeds: {failed}"
                    )
                episode = run_expert_episode(env, expert, seed)
                if not episode.success:
                    failed.append(seed)
                    bar.set_postfix(failed=len(failed))
                    continue
                for frame in episode_frames(episode, cfg.action_space):
                    dataset.add_frame(frame)
                dataset.save_episode()
                kept.append(seed)
                frames += len(episode)
                bar.update(1)
            bar.close()
        finally:
            dataset.finalize()  # writes parquet footers; also on failure so nothing is left open
            env.close()
        info = {
            "task": cfg.task,
            "action_space": cfg.action_space,
            "first_seed": cfg.seed,
            "seeds": kept,
            "failed_seeds": failed,
            "fps": fps,
            "images": cfg.images,
            "vcodec": cfg.vcodec if use_videos else None,
            "image_size": list(cfg.image_size),
            "cameras": list(cfg.cameras),
            # Evaluate with the same limit (`--env.episode_length`); None: the task's default.
            "episode_length": cfg.episode_length,
            "expert_options": expert.options(),
        }
        (staging / RECORDING_INFO).write_text(json.dumps(info, indent=2))
        write_annotation_info(staging, GRIPPER_INDEX, (DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD))
    summary = {
        "task": cfg.task,
        "action_space": cfg.action_space,
        "root": str(cfg.root.absolute()),
        "repo_id": cfg.repo_id,
        "episodes": len(kept),
        "frames": frames,
        "seeds_tried": len(kept) + len(failed),
        "seeds_failed": len(failed),
        "size_mb": dir_size_bytes(cfg.root) / 2**20,
        "seconds": time.perf_counter() - start,
    }
    if cfg.push_to_hub:
        LeRobotDataset(cfg.repo_id, root=cfg.root, video_backend="pyav").push_to_hub()
    return summary


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="lerobot-ghcbc-record",
        description="Record scripted-expert demonstrations of a Sawyer task into a LeRobotDataset (v3.0).",
        formatter_class=HelpFormatter,
    )
    p.add_argument("--task", required=True, help=f"one of: {', '.join(TASKS)}")
    p.add_argument(
        "--root",
        type=Path,
        required=True,
        help="output dataset directory: a new path, or an existing dataset with --overwrite",
    )
    p.add_argument("--num-episodes", type=int, default=50, help="successful episodes to keep")
    p.add_argument("--action-space", default="ee_pose", help=f"one of: {', '.join(ACTION_SPACES)}")
    p.add_argument("--repo-id", default=None, help="default: local/ghcbc_sawyer_<task>_<action-space>")
    p.add_argument(
        "--seed", type=int, default=0, help="first seed; failed seeds are skipped, next seeds used"
    )
    p.add_argument("--images", default="video", help=f"wrist image storage, one of: {', '.join(IMAGE_MODES)}")
    p.add_argument("--vcodec", default=DEFAULT_VCODEC, help="video codec (PyAV encoder) for --images video")
    p.add_argument(
        "--image-size",
        type=int,
        nargs=2,
        metavar=("H", "W"),
        default=list(WRIST_IMAGE_SIZE),
        help="image height and width of every camera, pixels (evaluate with --env.image_height H --env.image_width W)",
    )
    p.add_argument(
        "--cameras",
        default=",".join(DEFAULT_CAMERAS),
        help=f"comma-separated cameras from {', '.join(CAMERAS)}, one video each (evaluate with --env.cameras)",
    )
    p.add_argument(
        "--episode-length",
        type=int,
        default=None,
        help="env step limit per demo (default: the task's); evaluate with --env.episode_length N",
    )
    p.add_argument(
        "--carry-height",
        type=float,
        default=None,
        help="sort only: the expert's carry height, m above the table (default 0.20)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an existing --root dataset once the new one is done (refused for anything else)",
    )
    p.add_argument("--push-to-hub", action="store_true", help="upload with LeRobotDataset.push_to_hub")
    p.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    os.environ.setdefault("SVT_LOG", "1")  # SVT-AV1 prints its config banner for every episode otherwise
    try:
        cfg = RecordConfig(
            task=args.task,
            root=args.root,
            num_episodes=args.num_episodes,
            action_space=args.action_space,
            repo_id=args.repo_id,
            seed=args.seed,
            images=args.images,
            vcodec=args.vcodec,
            image_size=tuple(args.image_size),
            cameras=args.cameras,
            episode_length=args.episode_length,
            carry_height=args.carry_height,
            overwrite=args.overwrite,
            push_to_hub=args.push_to_hub,
            progress=not args.no_progress,
        )
        check_output_root(cfg.root, cfg.overwrite)
    except (ValueError, DatasetExistsError) as e:
        return fail("lerobot-ghcbc-record", e)
    raise_on_sigterm()
    try:
        summary = record(cfg)
    except KeyboardInterrupt:
        print("lerobot-ghcbc-record: interrupted; nothing was written to --root", file=sys.stderr)
        return 130
    except OSError as e:  # e.g. --root on a read-only or full disk: the staging dir is already gone
        return fail("lerobot-ghcbc-record", f"--root {cfg.root}: {e}")
    print(
        f"Recorded {summary['episodes']} episodes ({summary['frames']} frames) of {summary['task']} "
        f"[{summary['action_space']}] to {summary['root']} in {summary['seconds']:.1f} s; "
        f"seeds tried {summary['seeds_tried']}, failed {summary['seeds_failed']}; "
        f"{summary['size_mb']:.1f} MB on disk"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
