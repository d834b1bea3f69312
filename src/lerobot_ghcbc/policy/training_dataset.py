"""What GHCBC checks in a training dataset's files before the first step (the config only
validates the values it is handed; this module reads them).

Two callers:
- :class:`~lerobot_ghcbc.policy.modeling_ghcbc.GHCBCPolicy` built with ``dataset_meta`` (training
  from Python, and lerobot-train where the parse-time check could not find the dataset);
- ``GHCBCConfig.__post_init__`` of a fresh config under ``lerobot-train``: the dataset named by
  ``--dataset.root`` / ``--dataset.repo_id`` (read with LeRobot's public ``parser.parse_arg``, as
  LeRobot's own configs re-read ``--policy.path``) is checked while the command line is parsed,
  so a mismatch is one line ``error: ...`` from ``lerobot.configs.parser.wrap`` instead of a
  traceback out of ``make_policy``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Protocol

from lerobot_ghcbc.segments import read_annotation_info


class GHCBCConfig(Protocol):
    """What this module uses of ``GHCBCConfig`` (a protocol: the config module imports this one)."""

    def validate_features(self) -> None: ...

    def check_dataset_annotations(
        self, dataset_features: dict[str, Any], annotation_info: dict | None, root: str | None
    ) -> None: ...


INFO_FILE = "meta/info.json"


def check_training_dataset(config: GHCBCConfig, features: dict[str, Any], root: str | Path | None) -> None:
    """Raise ``GHCBCConfigError`` unless the dataset (its ``meta/info.json`` ``features``, at
    ``root``) carries the annotations ``config`` trains on, segmented at its thresholds."""
    root = None if root is None else str(root)
    config.check_dataset_annotations(features, read_annotation_info(root), root)


def check_command_line_dataset(config: GHCBCConfig, args: list[str] | None = None) -> None:
    """Under ``lerobot-train``: validate ``config`` against the features of the local dataset that
    the command line (``args``, default ``sys.argv[1:]``) names, as ``make_policy`` will fill them.
    Nothing happens without such a dataset (another command, a Hub-only dataset, a rename map)."""
    from lerobot.configs import parser

    repo_id = parser.parse_arg("dataset.repo_id", args)
    root = parser.parse_arg("dataset.root", args)
    if repo_id is None or parser.parse_arg("rename_map", args) is not None:
        return
    if root is None:
        from lerobot.utils.constants import HF_LEROBOT_HOME

        root = str(HF_LEROBOT_HOME / repo_id)
    features = _dataset_features(Path(root))
    if features is None:
        return
    from dataclasses import replace

    from lerobot.configs.types import FeatureType
    from lerobot.utils.feature_utils import dataset_to_policy_features

    policy_features = dataset_to_policy_features(features)
    outputs = {key: ft for key, ft in policy_features.items() if ft.type is FeatureType.ACTION}
    inputs = {key: ft for key, ft in policy_features.items() if key not in outputs}
    filled = replace(config, input_features=inputs, output_features=outputs)  # type: ignore[type-var]  # as make_policy fills it
    filled.validate_features()
    check_training_dataset(filled, features, root)


def _dataset_features(root: Path) -> dict[str, Any] | None:
    try:
        return json.loads((root / INFO_FILE).read_text()).get("features")
    except (OSError, ValueError, AttributeError):
        return None
