"""`lerobot-ghcbc-annotate` reproduces the recorder's annotations on a dataset that lacks them."""

import numpy as np
from lerobot.datasets.dataset_tools import remove_feature
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from lerobot_ghcbc.constants import REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE
from lerobot_ghcbc.datasets import annotate

ANNOTATIONS = [REFERENCE_STATE, REFERENCE_EE_POSE, STEPS_SINCE_TOGGLE]


def _columns(ds: LeRobotDataset) -> dict[str, np.ndarray]:
    return ds.hf_dataset.select_columns(ANNOTATIONS).with_format("numpy")[:]


def test_annotate_matches_recorder(record_dataset, tmp_path, capsys):
    root, repo_id = record_dataset("sort")  # sort toggles the gripper twice per episode
    recorded = LeRobotDataset(repo_id, root=root)
    bare = remove_feature(recorded, ANNOTATIONS, output_dir=tmp_path / "bare", repo_id="local/bare")
    assert not set(ANNOTATIONS) & set(bare.meta.features)

    out = tmp_path / "annotated"
    argv = ["--repo-id", "local/bare", "--root", str(tmp_path / "bare"), "--output-root", str(out)]
    assert annotate.main(argv) == 0
    annotated = LeRobotDataset("local/bare", root=out)
    for key in ANNOTATIONS:
        np.testing.assert_array_equal(_columns(annotated)[key], _columns(recorded)[key])
        assert annotated.meta.features[key]["shape"] == recorded.meta.features[key]["shape"]
        assert key in annotated.meta.stats
    assert annotated[0]["observation.images.wrist"].shape == (3, 120, 160)

    assert annotate.main(argv) == 2  # existing output refused
    assert "already exists" in capsys.readouterr().err
    assert annotate.main([*argv[:4], "--output-root", str(tmp_path / "x"), "--state-key", "nope"]) == 2
    assert "'nope' not in the dataset" in capsys.readouterr().err
