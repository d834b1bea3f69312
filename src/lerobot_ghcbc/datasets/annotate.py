"""`lerobot-ghcbc-annotate`: add the GHCBC annotations to any LeRobotDataset with a gripper channel.

GHCBC's training reads, per frame, the reference poses at the last gripper toggle and the steps
since then (`lerobot_ghcbc.policy.pose_vectors.segment_annotations`). Our recorder writes them;
this command computes the same values for any other dataset (e.g. one recorded with
`lerobot-record` on a real robot) and writes a new dataset with LeRobot's
`dataset_tools.add_features`, atomically, next to the source. The source is never modified.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from lerobot_ghcbc.constants import ACTION, OBS_EE_POSE, OBS_STATE
from lerobot_ghcbc.datasets.features import GRIPPER_ACTION_INDEX, annotate_episode
from lerobot_ghcbc.datasets.storage import DatasetExistsError, atomic_output_dir, check_output_root


def compute_annotations(
    dataset,
    action_key: str = ACTION,
    state_key: str = OBS_STATE,
    ee_pose_key: str | None = OBS_EE_POSE,
    gripper_index: int = GRIPPER_ACTION_INDEX,
) -> dict[str, np.ndarray]:
    """(N, D) float32 annotations for every frame of `dataset` (a `LeRobotDataset`), in frame order."""
    for key in (action_key, state_key, ee_pose_key):
        if key is not None and key not in dataset.meta.features:
            raise ValueError(f"Feature {key!r} not in the dataset; it has {sorted(dataset.meta.features)}")
    action_dim = dataset.meta.features[action_key]["shape"][0]
    if not -action_dim <= gripper_index < action_dim:
        raise ValueError(
            f"--gripper-index {gripper_index} is out of range for {action_key!r} of {action_dim} channels"
        )
    keys = ["index", "episode_index", action_key, state_key] + ([ee_pose_key] if ee_pose_key else [])
    # Only the low-dimensional columns: no image is decoded.
    columns = dataset.hf_dataset.select_columns(keys).with_format("numpy")[:]
    if not np.array_equal(columns["index"], np.arange(len(columns["index"]))):
        raise ValueError("Dataset frames are not stored in index order; cannot align annotations")
    episodes = columns["episode_index"]
    parts: list[dict[str, np.ndarray]] = []
    for ep in np.unique(episodes):  # episodes are contiguous runs of frames
        rows = episodes == ep
        parts.append(
            annotate_episode(
                np.asarray(columns[action_key][rows], dtype=np.float32),
                np.asarray(columns[state_key][rows], dtype=np.float32),
                np.asarray(columns[ee_pose_key][rows], dtype=np.float32) if ee_pose_key else None,
                gripper_index=gripper_index,
            )
        )
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def annotate_dataset(
    repo_id: str,
    root: Path,
    output_root: Path,
    output_repo_id: str | None = None,
    overwrite: bool = False,
    **keys,
) -> Path:
    """Write `root` plus the GHCBC annotation features to `output_root`; returns `output_root`."""
    from lerobot.datasets.compute_stats import get_feature_stats
    from lerobot.datasets.dataset_tools import add_features
    from lerobot.datasets.io_utils import load_stats, write_stats
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    output_root = check_output_root(output_root, overwrite)
    if output_root == Path(root).expanduser().absolute():
        raise ValueError("--output-root must differ from --root (the source is never modified)")
    dataset = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    annotations = compute_annotations(dataset, **keys)
    new_features = {
        key: (values, {"dtype": "float32", "shape": (values.shape[1],), "names": None})
        for key, values in annotations.items()
    }
    with atomic_output_dir(output_root, overwrite) as staging:
        add_features(dataset, new_features, output_dir=staging, repo_id=output_repo_id or repo_id)
        # add_features copies the source's stats only; normalisation needs the new keys' too.
        stats = load_stats(staging) or {}
        for key, values in annotations.items():
            stats[key] = get_feature_stats(values, axis=0, keepdims=False)
        write_stats(stats, staging)
    return output_root


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="lerobot-ghcbc-annotate",
        description="Add GHCBC's reference-pose annotations to a LeRobotDataset, writing a new dataset.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--repo-id", required=True, help="source dataset repo id")
    p.add_argument("--root", type=Path, required=True, help="source dataset directory")
    p.add_argument("--output-root", type=Path, required=True, help="new dataset directory (must not exist)")
    p.add_argument("--output-repo-id", default=None, help="default: the source repo id")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --output-root")
    p.add_argument("--action-key", default=ACTION, help="feature holding the gripper command")
    p.add_argument(
        "--gripper-index", type=int, default=GRIPPER_ACTION_INDEX, help="gripper channel of the action"
    )
    p.add_argument("--state-key", default=OBS_STATE, help="joint pose feature (reference_state)")
    p.add_argument(
        "--ee-pose-key", default=OBS_EE_POSE, help="EE pose feature; 'none' to skip reference_ee_pose"
    )
    args = p.parse_args(argv)
    try:
        out = annotate_dataset(
            args.repo_id,
            args.root,
            args.output_root,
            args.output_repo_id,
            args.overwrite,
            action_key=args.action_key,
            state_key=args.state_key,
            ee_pose_key=None if args.ee_pose_key.lower() == "none" else args.ee_pose_key,
            gripper_index=args.gripper_index,
        )
    except (ValueError, DatasetExistsError) as e:
        print(f"lerobot-ghcbc-annotate: error: {e}", file=sys.stderr)
        return 2
    print(f"Wrote the annotated dataset to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
