"""`lerobot-ghcbc-annotate`: add the GHCBC annotations to any LeRobotDataset with a gripper channel.

GHCBC's training reads, per frame, the reference poses at the last gripper toggle and the steps
since then (`lerobot_ghcbc.policy.pose_vectors.segment_annotations`). Our recorder writes them;
this command computes the same values for any other dataset (e.g. one recorded with
`lerobot-record` on a real robot) and writes a new dataset with LeRobot's
`dataset_tools.add_features`, atomically, next to the source. The source is never modified.

A dataset annotated by an earlier release (keys `ghcbc.*`) is converted instead: its annotations
are copied, values unchanged, under today's `observation.ghcbc.*` names (`constants.ANNOTATION_KEYS`).

Layouts handled (the command prints the `lerobot-train` flags that match what it wrote):
- no EE pose feature: only the joint reference is written (train with `--policy.pose_input=joint`);
- the state *is* the EE pose (`--ee-pose-key` equal to `--state-key`): both references are written;
- any state width and gripper channel (found by its name, else `--gripper-index`);
- a gripper command in other units than [0, 1] (e.g. an SO-101's `gripper.pos`, 0-100): the
  toggle thresholds must then be given in those units; without them the command stops and names
  both flags with values read off the command's span (60 % / 40 % of it, the paper's 0.6 / 0.4).
"""

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lerobot_ghcbc.constants import (
    ACTION,
    ANNOTATION_INFO,
    ANNOTATION_KEYS,
    LEGACY_ANNOTATION_KEYS,
    OBS_EE_POSE,
    OBS_STATE,
    RECORDING_INFO,
)
from lerobot_ghcbc.datasets.check import check_dataset
from lerobot_ghcbc.datasets.features import annotate_episode, write_annotation_info
from lerobot_ghcbc.datasets.storage import (
    INFO_FILE,
    atomic_output_dir,
    check_output_root,
)
from lerobot_ghcbc.errors import HelpFormatter, UsageError, fail
from lerobot_ghcbc.segments import (
    DEFAULT_CLOSE_THRESHOLD,
    DEFAULT_OPEN_THRESHOLD,
    read_annotation_info,
    toggle_steps,
)
from lerobot_ghcbc.world import GRIPPER_INDEX

PROG = "lerobot-ghcbc-annotate"
AUTO = "auto"
NONE = "none"
OUTPUT_SUFFIX = "_ghcbc"  # default --output-root: <root>_ghcbc beside the source
# A command within [0, 1] up to this much (teleoperation noise) takes the paper's thresholds.
UNIT_TOLERANCE = 0.05


@dataclass
class AnnotationKeys:
    """Resolved feature keys and gripper channel of one dataset (what `auto` turned into)."""

    action_key: str = ACTION
    state_key: str = OBS_STATE
    ee_pose_key: str | None = OBS_EE_POSE
    gripper_index: int = GRIPPER_INDEX


def vector_features(features: dict) -> list[str]:
    """The 1-D float features of a dataset, LeRobot's bookkeeping columns (timestamp, ...) left out."""
    from lerobot.utils.constants import DEFAULT_FEATURES

    return sorted(
        k
        for k, f in features.items()
        if k not in DEFAULT_FEATURES and f["dtype"] in ("float32", "float64") and len(f["shape"]) == 1
    )


def channel_names(feature: dict) -> list | None:
    """The channel names of a vector feature (LeRobot's list, or its older {"motors": [...]}), or None."""
    names = feature.get("names")
    if isinstance(names, dict):  # {"motors": [...]}: LeRobot's older layout
        names = next(iter(names.values()), None)
    return names if isinstance(names, list) else None


def gripper_channels(feature: dict) -> list[int]:
    """Indices of the channels whose name contains "gripper" (none when the channels are unnamed)."""
    return [i for i, name in enumerate(channel_names(feature) or []) if "gripper" in str(name).lower()]


def gripper_channel(feature: dict) -> int | None:
    """Index of the single channel whose name contains "gripper", or None."""
    hits = gripper_channels(feature)
    return hits[0] if len(hits) == 1 else None


def resolve_keys(
    features: dict,
    action_key: str = ACTION,
    state_key: str = OBS_STATE,
    ee_pose_key: str | None = AUTO,
    gripper_index: int | str = AUTO,
) -> AnnotationKeys:
    """Check the keys against `features` (a dataset's `meta.features`); resolve the `auto` values.

    `ee_pose_key="auto"` takes `observation.ee_pose` when present, else none; `gripper_index="auto"`
    takes the action channel named "gripper", else channel 7.
    """
    vectors = vector_features(features)
    for flag, key in (("--action-key", action_key), ("--state-key", state_key)):
        if key not in vectors:
            raise UsageError(
                f"{flag} {key!r} is not a vector feature of the dataset; expected one of {vectors}"
            )
    if ee_pose_key == AUTO:
        ee_pose_key = OBS_EE_POSE if OBS_EE_POSE in vectors else None
    elif ee_pose_key is not None and ee_pose_key not in vectors:
        raise UsageError(
            f"--ee-pose-key {ee_pose_key!r} is not a vector feature of the dataset; expected one of {vectors}, "
            f"or '{NONE}' when the dataset has no EE pose (then train with --policy.pose_input=joint)"
        )
    action_dim = features[action_key]["shape"][0]
    if gripper_index == AUTO:
        names = channel_names(features[action_key])
        hits = gripper_channels(features[action_key])
        if names is not None and len(hits) != 1:  # named channels, but not one gripper: never guess
            raise UsageError(
                f"--gripper-index: {len(hits)} channels of {action_key!r} are named 'gripper' "
                f"({[names[i] for i in hits]} of {names}); expected --gripper-index N, the channel of "
                "the one gripper GHCBC segments at"
            )
        gripper_index = hits[0] if hits else GRIPPER_INDEX
        if not 0 <= gripper_index < action_dim:
            raise UsageError(
                f"--gripper-index: no channel of {action_key!r} ({action_dim} channels, names "
                f"{features[action_key].get('names')}) is named 'gripper'; expected --gripper-index N "
                f"with 0 <= N < {action_dim}, the channel of the gripper command"
            )
    gripper_index = int(gripper_index)
    if not 0 <= gripper_index < action_dim:
        raise UsageError(
            f"--gripper-index {gripper_index} is out of range for {action_key!r} of {action_dim} channels; "
            f"expected 0 <= N < {action_dim}, the channel of the gripper command"
        )
    return AnnotationKeys(action_key, state_key, ee_pose_key, gripper_index)


def compute_annotations(
    dataset,
    action_key: str = ACTION,
    state_key: str = OBS_STATE,
    ee_pose_key: str | None = OBS_EE_POSE,
    gripper_index: int | str = GRIPPER_INDEX,
    thresholds: tuple[float, float] = (DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD),
) -> dict[str, np.ndarray]:
    """(N, D) float32 annotations for every frame of `dataset` (a `LeRobotDataset`), in frame order,
    segmented at the gripper toggles of the (close, open) ``thresholds``."""
    keys = resolve_keys(dataset.meta.features, action_key, state_key, ee_pose_key, gripper_index)
    columns = _low_dim_columns(dataset, keys)
    episodes = columns["episode_index"]
    parts: list[dict[str, np.ndarray]] = []
    for ep in np.unique(episodes):  # episodes are contiguous runs of frames
        rows = episodes == ep
        parts.append(
            annotate_episode(
                np.asarray(columns[keys.action_key][rows], dtype=np.float32),
                np.asarray(columns[keys.state_key][rows], dtype=np.float32),
                np.asarray(columns[keys.ee_pose_key][rows], dtype=np.float32) if keys.ee_pose_key else None,
                gripper_index=keys.gripper_index,
                thresholds=thresholds,
            )
        )
    return {key: np.concatenate([p[key] for p in parts]) for key in parts[0]}


def _low_dim_columns(dataset, keys: AnnotationKeys) -> dict[str, np.ndarray]:
    # Only the low-dimensional columns, each once (state and EE pose may be the same feature): no
    # image is decoded, and pyarrow refuses a column selected twice.
    wanted = ["index", "episode_index", keys.action_key, keys.state_key, keys.ee_pose_key]
    columns = dataset.hf_dataset.select_columns(list(dict.fromkeys(k for k in wanted if k))).with_format(
        "numpy"
    )
    columns = columns[:]
    if not np.array_equal(columns["index"], np.arange(len(columns["index"]))):
        raise ValueError("Dataset frames are not stored in index order; cannot align annotations")
    return columns


def choose_thresholds(
    dataset, keys: AnnotationKeys, close: float | None, open_: float | None
) -> tuple[float, float]:
    """The (close, open) toggle thresholds: the ones given, else the paper's 0.6 / 0.4 when the
    gripper command lies in [0, 1]. A command in other units (an SO-101's gripper.pos is 0-100) needs
    both given in them: refused, naming the flags and values at 60 % / 40 % of the command's span."""
    if (close is None) != (open_ is None):
        given, missing = ("close", "open") if open_ is None else ("open", "close")
        raise UsageError(
            f"--gripper-{given}-threshold given without --gripper-{missing}-threshold; expected both "
            "(a hysteresis band in the gripper command's units) or neither"
        )
    if close is not None and open_ is not None:
        if not open_ <= close:
            raise UsageError(
                f"--gripper-open-threshold {open_} / --gripper-close-threshold {close}: expected "
                "open <= close (paper: 0.4 / 0.6 for a command in [0, 1])"
            )
        return close, open_
    actions = np.asarray(_low_dim_columns(dataset, keys)[keys.action_key], dtype=np.float32)
    command = actions[:, keys.gripper_index]
    low, high = float(command.min()), float(command.max())
    if low >= -UNIT_TOLERANCE and high <= 1.0 + UNIT_TOLERANCE:
        return DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD
    span = high - low
    suggest = (float(f"{low + 0.6 * span:.3g}"), float(f"{low + 0.4 * span:.3g}"))
    names = channel_names(dataset.meta.features[keys.action_key])
    named = f" ({names[keys.gripper_index]!r})" if names and keys.gripper_index < len(names) else ""
    raise UsageError(
        f"--gripper-close-threshold / --gripper-open-threshold: the gripper command "
        f"{keys.action_key}[{keys.gripper_index}]{named} spans [{low:.3g}, {high:.3g}], not the [0, 1] the defaults "
        f"0.6 / 0.4 assume; expected both in its units, e.g. --gripper-close-threshold {suggest[0]:g} "
        f"--gripper-open-threshold {suggest[1]:g} (60 % / 40 % of its span), and the same "
        "--policy.gripper_close_threshold / --policy.gripper_open_threshold when training"
    )


def count_toggles(
    dataset,
    keys: AnnotationKeys,
    thresholds: tuple[float, float] = (DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD),
) -> tuple[int, float, float]:
    """Gripper toggles over all episodes, and the command's min and max (to explain zero toggles)."""
    columns = _low_dim_columns(dataset, keys)
    command = np.asarray(columns[keys.action_key], dtype=np.float32)[:, keys.gripper_index]
    episodes = columns["episode_index"]
    toggles = sum(len(toggle_steps(command[episodes == ep], *thresholds)) for ep in np.unique(episodes))
    return toggles, float(command.min()), float(command.max())


def check_toggles(
    dataset, keys: AnnotationKeys, thresholds: tuple[float, float], allow_none: bool = False
) -> None:
    """Refuse a gripper channel that never toggles in any episode (unless ``allow_none``): GHCBC's
    references would all be the episodes' first poses, which is almost always a wrong
    ``--gripper-index`` or thresholds in the wrong units, not a task without grasps."""
    toggles, low, high = count_toggles(dataset, keys, thresholds)
    if toggles or allow_none:
        return
    raise UsageError(
        f"--gripper-index {keys.gripper_index}: {keys.action_key}[{keys.gripper_index}] never toggles the gripper "
        f"in {dataset.meta.total_episodes} episodes (it spans [{low:.3g}, {high:.3g}]; closing needs a command "
        f"above --gripper-close-threshold {thresholds[0]:g}, opening one below --gripper-open-threshold "
        f"{thresholds[1]:g}), so every reference would be the episode's first pose; expected the gripper "
        "command's channel (--gripper-index N) or thresholds in its units, or --allow-no-toggles for a task "
        "that never grips; nothing was written"
    )


def annotate_dataset(
    repo_id: str,
    root: Path,
    output_root: Path,
    output_repo_id: str | None = None,
    overwrite: bool = False,
    **keys,
) -> Path:
    """Write `root` plus the GHCBC annotation features to `output_root`; returns `output_root`."""
    output_root = check_output_root(output_root, overwrite, "--output-root")
    check_separate(Path(root), output_root)
    return write_annotated(
        load_dataset(repo_id, root), output_root, output_repo_id or repo_id, overwrite, **keys
    )


def check_separate(root: Path, output_root: Path) -> None:
    source, output_root = root.expanduser().absolute(), output_root.expanduser().absolute()
    if output_root.is_relative_to(source) or source.is_relative_to(output_root):
        raise UsageError(
            f"--output-root {output_root} overlaps --root {source}; expected a separate directory "
            "(the source is never modified)"
        )


def write_annotated(
    dataset,
    output_root: Path,
    output_repo_id: str,
    overwrite: bool,
    thresholds: tuple[float, float] = (DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD),
    **keys,
) -> Path:
    """`dataset` plus its GHCBC annotations, written atomically to `output_root`, with the toggle
    thresholds they were segmented at (`meta/ghcbc_annotations.json`)."""
    from lerobot.datasets.compute_stats import get_feature_stats
    from lerobot.datasets.dataset_tools import add_features
    from lerobot.datasets.io_utils import load_stats, write_stats

    from lerobot_ghcbc.datasets.storage import no_per_episode_bars

    present = sorted(set(ANNOTATION_KEYS) & set(dataset.meta.features))
    if present:
        raise UsageError(
            f"--root {dataset.root} already holds the GHCBC annotations {present}; expected a dataset "
            "without them (train on this one directly)"
        )
    if legacy_keys(dataset.meta.features):
        return convert_legacy(dataset, output_root, output_repo_id, overwrite)
    annotations = compute_annotations(dataset, thresholds=thresholds, **keys)
    new_features = {
        key: (values, {"dtype": "float32", "shape": (values.shape[1],), "names": None})
        for key, values in annotations.items()
    }
    with atomic_output_dir(output_root, overwrite, "--output-root") as staging, no_per_episode_bars():
        add_features(dataset, new_features, output_dir=staging, repo_id=output_repo_id)
        # add_features copies the source's stats only; normalisation needs the new keys' too.
        stats = load_stats(staging) or {}
        for key, values in annotations.items():
            stats[key] = get_feature_stats(values, axis=0, keepdims=False)
        write_stats(stats, staging)
        write_annotation_info(
            staging, int(resolve_keys(dataset.meta.features, **keys).gripper_index), thresholds
        )
    return output_root


def legacy_keys(features: dict) -> list[str]:
    """The annotation keys of an earlier release (``ghcbc.*``) among a dataset's ``features``."""
    return sorted(set(LEGACY_ANNOTATION_KEYS) & set(features))


def convert_legacy(dataset, output_root: Path, output_repo_id: str, overwrite: bool) -> Path:
    """`dataset` with its ``ghcbc.*`` annotations renamed to ``observation.ghcbc.*`` (values and
    statistics unchanged), written atomically to `output_root` with our side files."""
    import shutil

    from lerobot.datasets.compute_stats import get_feature_stats
    from lerobot.datasets.dataset_tools import modify_features
    from lerobot.datasets.io_utils import load_stats, write_stats

    from lerobot_ghcbc.datasets.storage import no_per_episode_bars

    old = legacy_keys(dataset.meta.features)
    columns = dataset.hf_dataset.select_columns(["index", *old]).with_format("numpy")[:]
    if not np.array_equal(columns["index"], np.arange(len(columns["index"]))):
        raise ValueError("Dataset frames are not stored in index order; cannot convert the annotations")
    renamed = {
        LEGACY_ANNOTATION_KEYS[key]: (
            np.asarray(np.stack(columns[key]), dtype=np.float32).reshape(len(columns["index"]), -1),
            {**dataset.meta.features[key], "names": None},
        )
        for key in old
    }
    source_stats = dataset.meta.stats or {}
    with atomic_output_dir(output_root, overwrite, "--output-root") as staging, no_per_episode_bars():
        modify_features(
            dataset, add_features=renamed, remove_features=old, output_dir=staging, repo_id=output_repo_id
        )
        stats = {k: v for k, v in (load_stats(staging) or {}).items() if k not in old}
        for key in old:  # the source's statistics, or (a dataset written without them) computed
            new = LEGACY_ANNOTATION_KEYS[key]
            stats[new] = source_stats.get(key) or get_feature_stats(renamed[new][0], axis=0, keepdims=False)
        write_stats(stats, staging)
        for side_file in (ANNOTATION_INFO, RECORDING_INFO):  # LeRobot's tools copy only their own files
            if (Path(dataset.root) / side_file).is_file():
                shutil.copy2(Path(dataset.root) / side_file, staging / side_file)
    return output_root


def load_dataset(repo_id: str, root: Path):
    """The LeRobotDataset at `root`, refused with the flag named if `root` is not one."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    if not (Path(root) / INFO_FILE).is_file():
        raise UsageError(
            f"--root {root} is not a LeRobotDataset (no {INFO_FILE}); expected a dataset directory"
        )
    return LeRobotDataset(repo_id, root=root, video_backend="pyav")


def train_flags(
    keys: AnnotationKeys,
    output_root: Path,
    repo_id: str,
    thresholds: tuple[float, float] = (DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD),
) -> list[str]:
    """The `lerobot-train` flags that make GHCBC read what was written (defaults left out)."""
    flags = [f"--dataset.repo_id={repo_id}", f"--dataset.root={output_root}"]
    if keys.state_key != OBS_STATE:
        flags.append(f"--policy.state_key={keys.state_key}")
    if keys.ee_pose_key is None:
        flags.append("--policy.pose_input=joint")  # no p_t: GHCBC's EE-pose inputs are unavailable
    elif keys.ee_pose_key != OBS_EE_POSE:
        flags.append(f"--policy.ee_pose_key={keys.ee_pose_key}")
    if keys.gripper_index != GRIPPER_INDEX:
        flags.append(f"--policy.gripper_index={keys.gripper_index}")
    if thresholds[0] != DEFAULT_CLOSE_THRESHOLD:
        flags.append(f"--policy.gripper_close_threshold={thresholds[0]}")
    if thresholds[1] != DEFAULT_OPEN_THRESHOLD:
        flags.append(f"--policy.gripper_open_threshold={thresholds[1]}")
    return flags


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG,
        description="Add GHCBC's reference-pose annotations to a LeRobotDataset, writing a new dataset.",
        formatter_class=HelpFormatter,
    )
    p.add_argument("--root", type=Path, required=True, help="source dataset directory (never modified)")
    p.add_argument("--repo-id", default=None, help="source dataset repo id; default: local/<root name>")
    p.add_argument(
        "--output-root",
        type=Path,
        default=None,
        help=f"new dataset directory; default: <root>{OUTPUT_SUFFIX} beside the source",
    )
    p.add_argument("--output-repo-id", default=None, help="default: the source repo id")
    p.add_argument(
        "--gripper-close-threshold",
        type=float,
        default=None,
        help=f"gripper command that closes, in the command's units (default {DEFAULT_CLOSE_THRESHOLD}, the "
        "paper's, for a command in [0, 1]; required otherwise); train with the same "
        "--policy.gripper_close_threshold",
    )
    p.add_argument(
        "--gripper-open-threshold",
        type=float,
        default=None,
        help=f"gripper command that opens, in the command's units (default {DEFAULT_OPEN_THRESHOLD}, the "
        "paper's, for a command in [0, 1]; required otherwise); train with the same "
        "--policy.gripper_open_threshold",
    )
    p.add_argument(
        "--overwrite", action="store_true", help="replace an existing --output-root dataset (nothing else)"
    )
    p.add_argument(
        "--allow-no-toggles",
        action="store_true",
        help="annotate even if the gripper command never toggles (every reference is the episode's first pose)",
    )
    p.add_argument("--action-key", default=ACTION, help="feature holding the gripper command")
    p.add_argument(
        "--gripper-index",
        default=AUTO,
        help=f"gripper channel of the action; '{AUTO}': the channel named 'gripper', else {GRIPPER_INDEX}",
    )
    p.add_argument("--state-key", default=OBS_STATE, help="joint pose feature (reference_state)")
    p.add_argument(
        "--ee-pose-key",
        default=AUTO,
        help=f"EE pose feature (may equal --state-key); '{AUTO}': {OBS_EE_POSE} if present; '{NONE}': skip",
    )
    return p


def _parse_gripper_index(value: str) -> int | str:
    if value == AUTO:
        return AUTO
    try:
        return int(value)
    except ValueError:
        raise UsageError(
            f"--gripper-index {value!r} is not an integer; expected N >= 0 or '{AUTO}'"
        ) from None


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    root = args.root.expanduser().absolute()
    repo_id = args.repo_id or f"local/{root.name}"
    output_root = args.output_root or root.with_name(root.name + OUTPUT_SUFFIX)
    ee_pose_key = None if args.ee_pose_key.lower() == NONE else args.ee_pose_key
    try:
        gripper_index = _parse_gripper_index(args.gripper_index)
        # Checked before reading the source, so a refused output costs nothing.
        output_root = check_output_root(output_root, args.overwrite, "--output-root")
        check_separate(root, output_root)
        if (root / INFO_FILE).is_file():  # else load_dataset names what is missing
            check_dataset(root, repo_id)  # files whole and consistent, no NaN: before anything is written
        dataset = load_dataset(repo_id, root)
        # Annotated before the rename: converted as segmented then (its channel and thresholds).
        converting = bool(legacy_keys(dataset.meta.features))
        info = (read_annotation_info(root) or {}) if converting else {}
        if converting and (args.gripper_close_threshold, args.gripper_open_threshold) != (None, None):
            raise UsageError(
                f"--gripper-close-threshold/--gripper-open-threshold: {root} is converted as it was "
                "segmented (its meta/ghcbc_annotations.json thresholds); leave both flags out, or annotate "
                "the dataset it was made from to segment it anew"
            )
        if converting and gripper_index == AUTO and info.get("gripper_index") is not None:
            gripper_index = int(info["gripper_index"])
        keys = resolve_keys(
            dataset.meta.features, args.action_key, args.state_key, ee_pose_key, gripper_index
        )
        if converting:
            thresholds = (
                info.get("gripper_close_threshold", DEFAULT_CLOSE_THRESHOLD),
                info.get("gripper_open_threshold", DEFAULT_OPEN_THRESHOLD),
            )
        else:
            thresholds = choose_thresholds(
                dataset, keys, args.gripper_close_threshold, args.gripper_open_threshold
            )
        if not converting:
            check_toggles(dataset, keys, thresholds, args.allow_no_toggles)
        out = write_annotated(
            dataset, output_root, args.output_repo_id or repo_id, args.overwrite, thresholds, **vars(keys)
        )
    except (ValueError, OSError) as e:  # OSError: e.g. a read-only or full --output-root disk
        return fail(PROG, e)
    toggles, low, high = count_toggles(dataset, keys, thresholds)
    if keys.ee_pose_key is None and args.ee_pose_key == AUTO:
        others = [
            k
            for k in vector_features(dataset.meta.features)
            if k.startswith("observation.") and k != keys.state_key and k not in ANNOTATION_KEYS
        ]
        if others:
            print(
                f"note: no {OBS_EE_POSE} feature, so no EE-pose reference was written (GHCBC trains on the "
                f"joint pose alone); if one of {others} is the EE pose, rerun with --ee-pose-key KEY"
            )
    if converting:
        print(f"Converted the GHCBC annotations of {root} to {', '.join(ANNOTATION_KEYS)} in {out}")
    else:
        print(
            f"Wrote the annotated dataset to {out} ({toggles} gripper toggles on {keys.action_key}[{keys.gripper_index}])"
        )
    if toggles == 0 and not converting:  # only with --allow-no-toggles
        print(
            f"note: no gripper toggle ({keys.action_key}[{keys.gripper_index}] spans [{low:.3g}, {high:.3g}]): "
            "every frame's reference is its episode's first pose (--allow-no-toggles)"
        )
    print(
        "Train on it with: lerobot-train --policy.type=ghcbc "
        + " ".join(train_flags(keys, out, args.output_repo_id or repo_id, thresholds))
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
