"""`lerobot-ghcbc-annotate` reproduces the recorder's annotations on a dataset that lacks them, and
works on other layouts (no EE pose, another gripper channel, state = EE pose, a 4-D state)."""

from functools import partial
from pathlib import Path

import numpy as np
import pytest
from lerobot.configs.types import FeatureType
from lerobot.datasets.dataset_tools import remove_feature
from lerobot.datasets.lerobot_dataset import LeRobotDataset
from lerobot.utils.feature_utils import dataset_to_policy_features

from lerobot_ghcbc.constants import (
    ACTION,
    OBS_EE_POSE,
    OBS_STATE,
    REFERENCE_EE_POSE,
    REFERENCE_STATE,
    STEPS_SINCE_TOGGLE,
)
from lerobot_ghcbc.datasets import annotate
from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.training_dataset import check_training_dataset
from lerobot_ghcbc.segments import read_annotation_info, segment_annotations

ANNOTATIONS = [REFERENCE_STATE, REFERENCE_EE_POSE, STEPS_SINCE_TOGGLE]


def _columns(ds: LeRobotDataset) -> dict[str, np.ndarray]:
    return ds.hf_dataset.select_columns(ANNOTATIONS).with_format("numpy")[:]


@pytest.mark.slow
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
    assert "--state-key 'nope' is not a vector feature" in capsys.readouterr().err


def make_foreign_dataset(
    root: Path,
    state_dim: int = 8,
    ee_pose: bool = True,
    gripper_index: int = 7,
    action_names: list | None = None,
) -> LeRobotDataset:
    """A small LeRobotDataset without annotations, as another recorder writes it: tiny PNG camera
    `observation.image`, a `state_dim` state, maybe an EE pose, the gripper command at `gripper_index`."""
    action_dim = max(state_dim, gripper_index + 1)
    features = {
        "observation.image": {"dtype": "image", "shape": (8, 8, 3), "names": ["height", "width", "channels"]},
        OBS_STATE: {"dtype": "float32", "shape": (state_dim,), "names": None},
        ACTION: {"dtype": "float32", "shape": (action_dim,), "names": action_names},
    }
    if ee_pose:
        features[OBS_EE_POSE] = {"dtype": "float32", "shape": (8,), "names": None}
    ds = LeRobotDataset.create("local/foreign", fps=10, features=features, root=root, use_videos=False)
    rng = np.random.default_rng(0)
    for length, close_at in ((12, 4), (9, 6)):
        for t in range(length):
            action = rng.normal(size=action_dim).astype(np.float32)
            action[gripper_index] = float(t >= close_at)
            frame = {
                "observation.image": rng.integers(0, 256, (8, 8, 3), dtype=np.uint8),
                OBS_STATE: rng.normal(size=state_dim).astype(np.float32),
                ACTION: action,
                "task": "t",
            }
            if ee_pose:
                frame[OBS_EE_POSE] = rng.normal(size=8).astype(np.float32)
            ds.add_frame(frame)
        ds.save_episode()
    ds.finalize()
    return LeRobotDataset("local/foreign", root=root)


def _flag_values(stdout: str) -> dict[str, str]:
    line = next(line for line in stdout.splitlines() if line.startswith("Train on it with:"))
    return dict(flag[2:].split("=", 1) for flag in line.split() if flag.startswith("--") and "=" in flag)


LAYOUTS = {
    # name: (dataset kwargs, extra CLI args, annotation keys expected)
    "no_ee_pose": ({"ee_pose": False}, [], {REFERENCE_STATE, STEPS_SINCE_TOGGLE}),
    "gripper_named": (
        {"gripper_index": 2, "action_names": ["x", "y", "gripper", "z", "a", "b", "c", "d"]},
        [],
        {REFERENCE_STATE, REFERENCE_EE_POSE, STEPS_SINCE_TOGGLE},
    ),
    "gripper_flag": ({"gripper_index": 0}, ["--gripper-index", "0"], None),
    "state_is_ee_pose": (
        {"state_dim": 4, "ee_pose": False, "gripper_index": 3},
        ["--ee-pose-key", OBS_STATE, "--gripper-index", "3"],
        {REFERENCE_STATE, REFERENCE_EE_POSE, STEPS_SINCE_TOGGLE},
    ),
    "state_4d": ({"state_dim": 4, "ee_pose": False, "gripper_index": 3}, ["--gripper-index", "3"], None),
}


@pytest.mark.slow
@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_annotate_other_layouts_with_only_root(layout, tmp_path, capsys):
    """`lerobot-ghcbc-annotate --root R` (the command the training error suggests) works, and the
    lerobot-train flags it prints give a config whose features check out on the written dataset."""
    kwargs, extra, expected = LAYOUTS[layout]
    source = make_foreign_dataset(tmp_path / "src", **kwargs)
    assert annotate.main(["--root", str(tmp_path / "src"), *extra]) == 0
    out = tmp_path / "src_ghcbc"
    flags = _flag_values(capsys.readouterr().out)
    assert flags["dataset.root"] == str(out)
    written = LeRobotDataset(flags["dataset.repo_id"], root=out)
    new_keys = set(written.meta.features) - set(source.meta.features)
    if expected is not None:
        assert new_keys == expected
    gripper = int(flags.get("policy.gripper_index", 7))
    columns = written.hf_dataset.with_format("numpy")[:]
    episode = columns["episode_index"] == 0
    reference = segment_annotations(columns[ACTION][episode][:, gripper], columns[OBS_STATE][episode], None)
    np.testing.assert_array_equal(columns[REFERENCE_STATE][episode], reference[REFERENCE_STATE])
    if REFERENCE_EE_POSE in new_keys and flags.get("policy.ee_pose_key") == OBS_STATE:
        np.testing.assert_array_equal(columns[REFERENCE_EE_POSE], columns[REFERENCE_STATE])

    features = dataset_to_policy_features(written.meta.features)
    policy = {
        k[len("policy.") :]: v for k, v in flags.items() if k.startswith("policy.") and k != "policy.type"
    }
    config = GHCBCConfig(
        vision_backbone="small_cnn",
        resize_shape=(32, 32),
        input_features={k: f for k, f in features.items() if f.type is not FeatureType.ACTION},
        output_features={ACTION: features[ACTION]},
        **{k: int(v) if k == "gripper_index" else v for k, v in policy.items()},
    )
    config.validate_features()


@pytest.mark.slow
def test_missing_ee_pose_key_names_the_flag(tmp_path, capsys):
    make_foreign_dataset(tmp_path / "src", ee_pose=False)
    assert annotate.main(["--root", str(tmp_path / "src"), "--ee-pose-key", OBS_EE_POSE]) == 2
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert "--ee-pose-key 'observation.ee_pose'" in last and "'none'" in last
    assert not (tmp_path / "src_ghcbc").exists()


@pytest.mark.slow
def test_thresholds_are_recorded_and_checked_by_the_policy(tmp_path, capsys):
    """Other toggle thresholds segment the annotations, land in meta/ghcbc_annotations.json and in
    the printed flags; a policy with other thresholds is refused before training."""
    make_foreign_dataset(tmp_path / "src", state_dim=8, ee_pose=False, gripper_index=7)
    argv = [
        "--root",
        str(tmp_path / "src"),
        "--gripper-close-threshold",
        "0.7",
        "--gripper-open-threshold",
        "0.3",
    ]
    assert annotate.main(argv) == 0
    out = tmp_path / "src_ghcbc"
    flags = _flag_values(capsys.readouterr().out)
    assert (flags["policy.gripper_close_threshold"], flags["policy.gripper_open_threshold"]) == ("0.7", "0.3")
    info = read_annotation_info(out)
    assert (info["gripper_close_threshold"], info["gripper_open_threshold"]) == (0.7, 0.3)
    written = LeRobotDataset("local/src", root=out)
    features = dataset_to_policy_features(written.meta.features)
    make = partial(
        GHCBCConfig,
        vision_backbone="small_cnn",
        resize_shape=(32, 32),
        pose_input="joint",
        input_features={k: f for k, f in features.items() if f.type is not FeatureType.ACTION},
        output_features={ACTION: features[ACTION]},
    )
    check_training_dataset(
        make(gripper_close_threshold=0.7, gripper_open_threshold=0.3), written.meta.features, out
    )
    with pytest.raises(GHCBCConfigError, match=r"--policy\.gripper_close_threshold=0\.7"):
        check_training_dataset(make(), written.meta.features, out)
    assert (
        annotate.main([*argv[:2], "--output-root", str(tmp_path / "y"), "--gripper-open-threshold", "0.9"])
        == 2
    )
    assert "--gripper-open-threshold" in capsys.readouterr().err


@pytest.mark.slow
def test_recorder_records_its_thresholds(record_dataset):
    root, _ = record_dataset("push_button")
    info = read_annotation_info(root)
    assert (info["gripper_close_threshold"], info["gripper_open_threshold"]) == (0.6, 0.4)


@pytest.mark.slow
def test_a_dataset_of_the_earlier_layout_is_converted(tmp_path, capsys):
    """Annotations under the earlier `ghcbc.*` keys: training refuses them, naming the command that
    converts them; that command renames them, values, statistics and side files unchanged."""
    from lerobot.datasets.dataset_tools import modify_features

    from lerobot_ghcbc.constants import ANNOTATION_INFO, LEGACY_ANNOTATION_KEYS

    make_foreign_dataset(tmp_path / "src", state_dim=8, ee_pose=True, gripper_index=7)
    assert annotate.main(["--root", str(tmp_path / "src"), "--output-root", str(tmp_path / "new")]) == 0
    current = LeRobotDataset("local/src", root=tmp_path / "new")
    values = _columns(current)
    old_names = {new: old for old, new in LEGACY_ANNOTATION_KEYS.items()}
    modify_features(  # the same dataset as an earlier release wrote it
        current,
        add_features={old_names[k]: (np.stack(values[k]), current.meta.features[k]) for k in ANNOTATIONS},
        remove_features=ANNOTATIONS,
        output_dir=tmp_path / "old",
        repo_id="local/src",
    )
    (tmp_path / "old" / ANNOTATION_INFO).write_text((tmp_path / "new" / ANNOTATION_INFO).read_text())
    old = LeRobotDataset("local/src", root=tmp_path / "old")
    config = GHCBCConfig(
        vision_backbone="small_cnn",
        input_features={
            k: f for k, f in dataset_to_policy_features(old.meta.features).items() if k != ACTION
        },
        output_features={ACTION: dataset_to_policy_features(old.meta.features)[ACTION]},
        image_key="observation.image",
        resize_shape=(32, 32),
    )
    old_root = tmp_path / "old"
    command = f"lerobot-ghcbc-annotate --root {old_root} --output-root {old_root}_ghcbc"
    with pytest.raises(GHCBCConfigError, match=command):
        check_training_dataset(config, old.meta.features, old_root)

    capsys.readouterr()  # converting keeps the recorded segmentation: new thresholds are refused
    argv = ["--root", str(old_root), "--output-root", f"{old_root}_ghcbc"]
    assert annotate.main([*argv, "--gripper-open-threshold", "0.3"]) == 2
    assert "converted as it was segmented" in capsys.readouterr().err
    assert annotate.main(argv) == 0
    assert "Converted the GHCBC annotations" in capsys.readouterr().out
    converted = LeRobotDataset("local/src", root=f"{old_root}_ghcbc")
    assert not set(LEGACY_ANNOTATION_KEYS) & set(converted.meta.features)
    for key in ANNOTATIONS:
        np.testing.assert_array_equal(np.stack(_columns(converted)[key]), np.stack(values[key]))
        np.testing.assert_allclose(converted.meta.stats[key]["mean"], current.meta.stats[key]["mean"])
    assert read_annotation_info(f"{old_root}_ghcbc") == read_annotation_info(tmp_path / "new")
    check_training_dataset(config, converted.meta.features, f"{old_root}_ghcbc")
