"""`lerobot-ghcbc-view`: write one episode of a LeRobotDataset as an animation and a PNG strip.

Outputs, in `--output-dir`: `episode_<i>.gif` (or `.mp4`) of the wrist frames, and
`episode_<i>.png`: a row of evenly spaced wrist frames above the EE trajectory (xyz over time, the
gripper command shaded, and the path seen from above).
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from lerobot_ghcbc.constants import ACTION, OBS_EE_POSE, OBS_WRIST_IMAGE
from lerobot_ghcbc.datasets.annotate import AUTO, gripper_channel, load_dataset, vector_features
from lerobot_ghcbc.datasets.check import check_dataset, is_dataset_dir
from lerobot_ghcbc.errors import HelpFormatter, UsageError, fail
from lerobot_ghcbc.world import GRIPPER_INDEX

PROG = "lerobot-ghcbc-view"


def resolve_view_keys(features: dict, image_key: str, ee_pose_key: str) -> tuple[str, str, int]:
    """The image key (`auto`: the wrist camera, else the only camera), the EE pose key and the
    gripper channel of the action (-1: none), checked against a dataset's `meta.features`."""
    images = sorted(k for k, f in features.items() if f["dtype"] in ("image", "video"))
    if image_key == AUTO:
        image_key = images[0] if len(images) == 1 else OBS_WRIST_IMAGE
    if image_key not in images:
        raise UsageError(
            f"--image-key {image_key!r} is not a camera of the dataset; expected one of {images}"
        )
    vectors = vector_features(features)
    if ee_pose_key not in vectors or features[ee_pose_key]["shape"][0] < 3:
        raise UsageError(
            f"--ee-pose-key {ee_pose_key!r} is not a vector feature of >= 3 channels (x y z first); "
            f"expected one of {vectors}"
        )
    if ACTION not in vectors:
        raise UsageError(f"the dataset has no {ACTION!r} feature; its features are {sorted(features)}")
    found = gripper_channel(features[ACTION])
    gripper = found if found is not None else GRIPPER_INDEX
    return image_key, ee_pose_key, gripper if gripper < features[ACTION]["shape"][0] else -1


def load_episode(dataset, episode: int, image_key: str, ee_pose_key: str) -> dict[str, np.ndarray]:
    """(T, H, W, 3) uint8 frames, (T, 3) EE positions, (T,) gripper commands of one episode."""
    if not 0 <= episode < dataset.num_episodes:
        raise UsageError(
            f"--episode {episode} is out of range: expected 0 <= N < {dataset.num_episodes} (the dataset's episodes)"
        )
    image_key, ee_pose_key, gripper = resolve_view_keys(dataset.meta.features, image_key, ee_pose_key)
    start = dataset.meta.episodes["dataset_from_index"][episode]
    end = dataset.meta.episodes["dataset_to_index"][episode]
    items = [dataset[i] for i in range(start, end)]
    frames = np.stack([(it[image_key].permute(1, 2, 0).numpy() * 255).round() for it in items]).astype(
        np.uint8
    )
    return {
        "frames": frames,
        "position": np.stack([it[ee_pose_key][:3].numpy() for it in items]),
        # No gripper channel (gripper < 0): nothing shaded.
        "gripper": np.array([float(it[ACTION][gripper]) if gripper >= 0 else 0.0 for it in items]),
        "task": items[0]["task"],
    }


def write_strip(episode: dict, path: Path, num_frames: int, fps: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    frames, pos, grip = episode["frames"], episode["position"], episode["gripper"]
    picks = np.linspace(0, len(frames) - 1, num_frames).round().astype(int)
    fig = plt.figure(figsize=(2.0 * num_frames, 4.6), constrained_layout=True)
    grid = fig.add_gridspec(2, num_frames, height_ratios=[1.0, 1.3])
    for col, t in enumerate(picks):
        ax = fig.add_subplot(grid[0, col])
        ax.imshow(frames[t])
        ax.set_title(f"t = {t / fps:.2f} s", fontsize=8)
        ax.axis("off")
    time_s = np.arange(len(pos)) / fps
    ax = fig.add_subplot(grid[1, : num_frames - 2])
    for i, name in enumerate("xyz"):
        ax.plot(time_s, pos[:, i], label=name)
    ax.fill_between(time_s, *ax.get_ylim(), where=grip > 0.5, color="grey", alpha=0.2, label="gripper closed")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("EE position (m)")
    ax.legend(fontsize=7, ncol=4)
    top = fig.add_subplot(grid[1, num_frames - 2 :])
    top.plot(pos[:, 1], pos[:, 0])
    top.scatter(pos[[0, -1], 1], pos[[0, -1], 0], c=["green", "red"], s=12, zorder=3)
    top.set_xlabel("y (m)")
    top.set_ylabel("x (m)")
    top.set_aspect("equal", adjustable="datalim")
    top.set_title("from above (start green)", fontsize=8)
    fig.suptitle(episode["task"], fontsize=10)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="lerobot-ghcbc-view",
        description="Write an episode as a GIF/MP4 of the wrist frames and a PNG strip with the EE trajectory.",
        formatter_class=HelpFormatter,
    )
    p.add_argument("--root", type=Path, required=True, help="dataset directory")
    p.add_argument("--repo-id", default=None, help="default: local/<root name>")
    p.add_argument("--episode", type=int, default=0)
    p.add_argument("--output-dir", type=Path, default=Path("."))
    p.add_argument("--format", choices=("gif", "mp4"), default="gif", help="animation format")
    p.add_argument("--num-frames", type=int, default=6, help="wrist frames in the PNG strip (>= 3)")
    p.add_argument(
        "--image-key", default=AUTO, help=f"camera feature; '{AUTO}': the only one, else {OBS_WRIST_IMAGE}"
    )
    p.add_argument("--ee-pose-key", default=OBS_EE_POSE, help="feature whose first 3 channels are the EE xyz")
    args = p.parse_args(argv)
    if args.num_frames < 3:
        p.error(f"argument --num-frames: expected >= 3, got {args.num_frames}")

    import imageio.v3 as iio

    try:
        if args.output_dir.exists() and not args.output_dir.is_dir():
            raise UsageError(
                f"--output-dir {args.output_dir} is a file; expected a directory (or a new path)"
            )
        if is_dataset_dir(args.root):  # files whole and consistent (NaN is shown, not refused)
            check_dataset(args.root, args.repo_id, check_finite=False)
        dataset = load_dataset(args.repo_id or f"local/{args.root.name}", args.root)
        episode = load_episode(dataset, args.episode, args.image_key, args.ee_pose_key)
        args.output_dir.mkdir(parents=True, exist_ok=True)
    except (ValueError, OSError) as e:
        return fail(PROG, e)
    anim = args.output_dir / f"episode_{args.episode}.{args.format}"
    if args.format == "gif":
        iio.imwrite(anim, episode["frames"], duration=1000 / dataset.fps, loop=0)
    else:
        iio.imwrite(anim, episode["frames"], fps=dataset.fps, codec="libx264", plugin="pyav")
    strip = args.output_dir / f"episode_{args.episode}.png"
    write_strip(episode, strip, args.num_frames, dataset.fps)
    print(f"Wrote {anim} and {strip}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
