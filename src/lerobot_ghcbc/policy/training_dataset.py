"""What GHCBC checks in a training dataset's files before the first step (the config only
validates the values it is handed; this module reads them).

Two callers:
- :class:`~lerobot_ghcbc.policy.modeling_ghcbc.GHCBCPolicy` built with ``dataset_meta`` (training
  from Python, and lerobot-train where the parse-time check could not find the dataset);
- ``GHCBCConfig.__post_init__`` of a fresh config under ``lerobot-train``: the dataset named by
  ``--dataset.root`` / ``--dataset.repo_id`` (read with LeRobot's public ``parser.parse_arg``, as
  LeRobot's own configs re-read ``--policy.path``) is checked while the command line is parsed,
  so a mismatch is one line ``error: ...`` from ``lerobot.configs.parser.wrap`` instead of a
  traceback out of ``make_policy``. The same pass checks the dataset's files
  (:func:`lerobot_ghcbc.datasets.check.check_dataset`: missing or cut-short files, ``meta/info.json``
  against the files, NaN / inf, LeRobot's v2.1 layout) and that every episode is at least as long
  as the chunk and the history window, so a bad dataset stops training before its first step.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Protocol

from lerobot_ghcbc.datasets.check import (
    INFO_FILE,
    DatasetError,
    DatasetSummary,
    check_dataset,
    is_dataset_dir,
)
from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.segments import read_annotation_info


class DatasetChecks(Protocol):
    """What this module uses of ``GHCBCConfig`` (a protocol: the config module imports this one)."""

    def validate_features(self) -> None: ...

    def check_dataset_annotations(
        self, dataset_features: dict[str, Any], annotation_info: dict | None, root: str | None
    ) -> None: ...

    chunk_size: int
    history_length: int

    @property
    def n_history_steps(self) -> int: ...



def check_training_dataset(config: DatasetChecks, features: dict[str, Any], root: str | Path | None) -> None:
    """Raise ``GHCBCConfigError`` unless the dataset (its ``meta/info.json`` ``features``, at
    ``root``) carries the annotations ``config`` trains on, segmented at its thresholds."""
    root = None if root is None else str(root)
    config.check_dataset_annotations(features, annotation_info=read_annotation_info(root), root=root)


def check_command_line_dataset(config: DatasetChecks, args: list[str] | None = None) -> None:
    """Under ``lerobot-train``: validate ``config`` against the features of the local dataset that
    the command line (``args``, default ``sys.argv[1:]``) names, as ``make_policy`` will fill them.
    Nothing happens without such a dataset (another command, a Hub-only dataset, a rename map)."""
    from lerobot.configs import parser

    repo_id = parser.parse_arg("dataset.repo_id", args)
    root = parser.parse_arg("dataset.root", args)
    if repo_id is None or parser.parse_arg("rename_map", args) is not None:
        return
    flag = "--dataset.root"
    if root is None:
        from lerobot.utils.constants import HF_LEROBOT_HOME

        root = str(HF_LEROBOT_HOME / repo_id)
        flag = f"--dataset.repo_id={repo_id}, stored at"
    if not is_dataset_dir(root):
        return  # not here (yet): LeRobot's loader downloads it or says what is missing
    summary = _checked_files(root, repo_id, flag)
    features = summary.features
    from dataclasses import replace

    from lerobot.configs.types import FeatureType
    from lerobot.utils.feature_utils import dataset_to_policy_features

    policy_features = dataset_to_policy_features(features)
    outputs = {key: ft for key, ft in policy_features.items() if ft.type is FeatureType.ACTION}
    inputs = {key: ft for key, ft in policy_features.items() if key not in outputs}
    filled = replace(config, input_features=inputs, output_features=outputs)  # type: ignore[type-var]  # as make_policy fills it
    filled.validate_features()
    check_training_dataset(filled, features, root)
    check_episode_lengths(
        config, summary, _selected_episodes(parser.parse_arg("dataset.episodes", args)), flag, repo_id
    )


# One check per dataset state and process: draccus may build the config more than once.
_CHECKED: dict[tuple, DatasetSummary] = {}


def _checked_files(root: str, repo_id: str, flag: str) -> DatasetSummary:
    info = Path(root) / INFO_FILE
    key = (str(Path(root).absolute()), repo_id, flag, info.stat().st_mtime_ns, info.stat().st_size)
    if key not in _CHECKED:
        try:
            _CHECKED[key] = check_dataset(root, repo_id, flag=flag)
        except DatasetError as error:
            raise GHCBCConfigError(str(error)) from None
    return _CHECKED[key]


def check_episode_lengths(
    config: DatasetChecks,
    summary: DatasetSummary,
    episodes: list[int] | None = None,
    flag: str = "--dataset.root",
    repo_id: str | None = None,
) -> None:
    """Raise ``GHCBCConfigError`` if an episode (of ``episodes``, default all) is shorter than the
    chunk or the history window: its samples would be mostly padding, and a chunk could never be
    learnt whole from it."""
    need = {"--policy.chunk_size": config.chunk_size}
    if config.n_history_steps:
        need["--policy.history_length"] = config.n_history_steps
    minimum = max(need.values())
    lengths = {ep: n for ep, n in summary.episode_lengths.items() if episodes is None or ep in episodes}
    short = sorted(ep for ep, n in lengths.items() if n < minimum)
    if not short:
        return
    first = min(short, key=lambda ep: (lengths[ep], ep))
    length = lengths[first]
    flags = " and ".join(f"{name}={value}" for name, value in need.items() if value > length)
    repo = repo_id or f"local/{summary.root.name}"
    shown = short if len(short) <= 20 else short[:20]
    raise GHCBCConfigError(
        f"{flag} {summary.root}: episode {first} ({summary.episode_files[first]}) has {length} frames, "
        f"fewer than {flags} ({len(short)} episode(s) are shorter than {minimum} frames); set "
        f"{' and '.join(name for name, value in need.items() if value > length)} to at most {length}, or "
        f"drop the short episodes with lerobot-edit-dataset --repo_id {repo} --root {summary.root} "
        f"--new_repo_id {repo}_long --new_root {summary.root}_long --operation.type delete_episodes "
        f'--operation.episode_indices "{shown}"' + (" (and the rest)" if len(short) > 20 else "")
    )


def _selected_episodes(value: str | None) -> list[int] | None:
    """``--dataset.episodes`` as a list, or None (all, or a value LeRobot will judge itself)."""
    if value is None:
        return None
    try:
        parsed = json.loads(value)
    except ValueError:
        return None
    return [int(ep) for ep in parsed] if isinstance(parsed, list) else None
