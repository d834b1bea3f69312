"""Other robots' datasets, end to end as a user runs them: `lerobot-ghcbc-annotate` (subprocess) ->
`lerobot-train --policy.type=ghcbc` with the flags it printed -> the checkpoint driven step by step
through LeRobot's own deployment path (`make_pre_post_processors(pretrained_path=...)`,
`GHCBCPolicy.from_pretrained`, `lerobot.common.control_utils.predict_action` on observations as the
robot returns them, built with `build_dataset_frame`).

Layouts (tests/integration/layouts.py): an SO-101 (joints in degrees, gripper.pos 0-100, two
cameras, no EE pose), an arm with its EE pose as `observation.eef_pose` and the gripper at channel
0, and a Meta-World-like dataset whose state is the EE pose (xyz + gripper, unnamed channels, a
gripper effort in [-1, 1]).

What the user must choose is asked for by the flag's name (thresholds for a gripper outside [0, 1],
the gripper channel of unnamed vectors), or found in the dataset (the channel named "gripper") and
recorded in it (meta/ghcbc_annotations.json); a policy that disagrees with the dataset stops before
step 1 with one line.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from lerobot_ghcbc.constants import ANNOTATION_INFO, REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE
from lerobot_ghcbc.presets import as_cli_flags
from tests.integration.conftest import last_line, run_cli
from tests.integration.layouts import LAYOUTS, episode_frames

TRAIN_PREFIX = "Train on it with: lerobot-train "
SUGGESTION = re.compile(r"--gripper-close-threshold (\S+) --gripper-open-threshold (\S+) \(60 %")


def annotate(source: Path, output: Path, *args: str, check: bool = True):
    repo_id = LAYOUTS[source.name].repo_id
    return run_cli(
        "lerobot-ghcbc-annotate", "--root", str(source), "--repo-id", repo_id, "--output-root", str(output),
        *args, check=check,
    )  # fmt: skip


def printed_train_flags(stdout: str) -> list[str]:
    line = next(line for line in stdout.splitlines() if line.startswith(TRAIN_PREFIX))
    return line[len(TRAIN_PREFIX) :].split()


def user_annotate_args(name: str, source: Path, tmp_path: Path) -> list[str]:
    """What the user passes the annotator for this layout, found as a user finds it: by running it
    bare first and reading the one-line error (the SO-101's thresholds come from its suggestion)."""
    if name != "so101":
        return list(LAYOUTS[name].annotate_args)
    bare = annotate(source, tmp_path / "refused", check=False)
    assert bare.returncode == 2 and not (tmp_path / "refused").exists()
    match = SUGGESTION.search(last_line(bare))
    assert match, bare.stderr
    return ["--gripper-close-threshold", match[1], "--gripper-open-threshold", match[2]]


# -- the annotator on each layout (no training: quick) ---------------------------------------------


@pytest.mark.slow
def test_so101_thresholds_are_asked_for_in_the_grippers_units(foreign_datasets, tmp_path):
    source = foreign_datasets["so101"]
    bare = annotate(source, tmp_path / "out", check=False)
    assert bare.returncode == 2
    line = last_line(bare)
    assert line.startswith(
        "lerobot-ghcbc-annotate: error: --gripper-close-threshold / --gripper-open-threshold"
    )
    assert "action[5] ('gripper.pos')" in line and "not the [0, 1]" in line
    close, open_ = map(float, SUGGESTION.search(line).groups())
    assert 2.0 < open_ < close < 35.0  # inside the command's span [~1, ~36]: crossed at every open/close

    done = annotate(
        source,
        tmp_path / "out",
        "--gripper-close-threshold",
        str(close),
        "--gripper-open-threshold",
        str(open_),
    )
    flags = printed_train_flags(done.stdout)
    assert "--policy.pose_input=joint" in flags and "--policy.gripper_index=5" in flags  # found by name
    assert f"--policy.gripper_close_threshold={close}" in flags
    assert f"--policy.gripper_open_threshold={open_}" in flags
    # 3 episodes x 3 toggles (open to approach, close on the object, open to release)
    assert "(9 gripper toggles on action[5])" in done.stdout
    info = json.loads((tmp_path / "out" / ANNOTATION_INFO).read_text())
    assert info == {"gripper_index": 5, "gripper_close_threshold": close, "gripper_open_threshold": open_}
    features = json.loads((tmp_path / "out" / "meta" / "info.json").read_text())["features"]
    assert {REFERENCE_STATE, STEPS_SINCE_TOGGLE} <= set(features) and REFERENCE_EE_POSE not in features
    assert {"observation.images.front", "observation.images.wrist"} <= set(features)


@pytest.mark.slow
def test_eef_pose_under_another_name_is_pointed_out(foreign_datasets, tmp_path):
    source = foreign_datasets["eef_pose"]
    bare = annotate(source, tmp_path / "auto")
    assert "rerun with --ee-pose-key KEY" in bare.stdout and "['observation.eef_pose']" in bare.stdout
    assert "--policy.pose_input=joint" in printed_train_flags(bare.stdout)

    done = annotate(source, tmp_path / "out", *LAYOUTS["eef_pose"].annotate_args)
    flags = printed_train_flags(done.stdout)
    assert "--policy.ee_pose_key=observation.eef_pose" in flags and "--policy.gripper_index=0" in flags
    assert not any(f.startswith("--policy.gripper_") and "threshold" in f for f in flags)  # [0, 1]: paper's
    assert "(9 gripper toggles on action[0])" in done.stdout
    features = json.loads((tmp_path / "out" / "meta" / "info.json").read_text())["features"]
    assert features[REFERENCE_EE_POSE]["shape"] == [8]


@pytest.mark.slow
def test_metaworld_unnamed_channels_ask_for_the_gripper_index(foreign_datasets, tmp_path):
    source = foreign_datasets["metaworld"]
    bare = annotate(source, tmp_path / "out", "--ee-pose-key", "observation.state", check=False)
    assert bare.returncode == 2
    assert last_line(bare).startswith(
        "lerobot-ghcbc-annotate: error: --gripper-index: no channel of 'action'"
    )
    effort = annotate(
        source, tmp_path / "out", "--ee-pose-key", "observation.state", "--gripper-index", "3", check=False
    )
    assert effort.returncode == 2 and "action[3] spans [-1, 1]" in last_line(effort)

    done = annotate(source, tmp_path / "out", *LAYOUTS["metaworld"].annotate_args)
    flags = printed_train_flags(done.stdout)
    for flag in ("--policy.ee_pose_key=observation.state", "--policy.gripper_index=3",
                 "--policy.gripper_close_threshold=0.2", "--policy.gripper_open_threshold=-0.2"):  # fmt: skip
        assert flag in flags
    assert "(9 gripper toggles on action[3])" in done.stdout
    columns = _columns(tmp_path / "out", LAYOUTS["metaworld"].repo_id)
    np.testing.assert_array_equal(
        columns[REFERENCE_EE_POSE], columns[REFERENCE_STATE]
    )  # state is the EE pose


def test_several_gripper_channels_are_not_guessed(tmp_path, capsys):
    """A bimanual layout (left_gripper, right_gripper) names no single gripper: asked for."""
    from lerobot_ghcbc.datasets import annotate as annotate_module
    from tests.datasets.test_annotate import make_foreign_dataset

    names = ["l_j1", "l_j2", "left_gripper", "r_j1", "r_j2", "r_j3", "r_j4", "right_gripper"]
    make_foreign_dataset(tmp_path / "bi", ee_pose=False, gripper_index=7, action_names=names)
    assert annotate_module.main(["--root", str(tmp_path / "bi")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert (
        "--gripper-index: 2 channels of 'action' are named 'gripper' (['left_gripper', 'right_gripper']"
        in err
    )
    assert annotate_module.main(["--root", str(tmp_path / "bi"), "--gripper-index", "7"]) == 0


def _columns(root: Path, repo_id: str) -> dict[str, np.ndarray]:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset(repo_id, root=root, video_backend="pyav")
    return ds.hf_dataset.select_columns([REFERENCE_STATE, REFERENCE_EE_POSE]).with_format("numpy")[:]


# -- annotate -> lerobot-train -> deploy, as subprocesses ----------------------------------------------


def train_args(flags: list[str], out: Path, steps: int = 2) -> list[str]:
    return [
        *flags, *as_cli_flags("tiny"), "--policy.device=cpu", "--policy.push_to_hub=false",
        "--wandb.enable=false", "--num_workers=0", "--batch_size=2", f"--steps={steps}",
        f"--save_freq={steps}", "--log_freq=1", "--dataset.video_backend=pyav", f"--output_dir={out}",
    ]  # fmt: skip


def drive_checkpoint(checkpoint: Path, layout_name: str, steps: int = 12) -> np.ndarray:
    """Run the checkpoint as `lerobot-rollout` / `lerobot-record` drive a policy on a robot: LeRobot's
    `predict_action` with the saved processors, on observations as the robot hands them over (a dict
    of floats per motor and HWC uint8 frames per camera, turned into the dataset's features by
    `build_dataset_frame`). Returns the (steps, action_dim) actions, in the robot's units."""
    import torch
    from lerobot.common.control_utils import predict_action
    from lerobot.policies.factory import make_pre_post_processors
    from lerobot.utils.feature_utils import build_dataset_frame

    from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
    from tests.integration.layouts import dataset_features

    layout = LAYOUTS[layout_name]
    policy = GHCBCPolicy.from_pretrained(str(checkpoint))
    policy.eval()
    preprocessor, postprocessor = make_pre_post_processors(policy.config, pretrained_path=str(checkpoint))
    policy.reset()
    preprocessor.reset()
    features = dataset_features(layout)
    actions = []
    torch.manual_seed(0)
    for robot_obs, frame in episode_frames(layout, seed=7, n=steps):
        if robot_obs is not None:  # a LeRobot robot: get_observation() -> build_dataset_frame
            observation = build_dataset_frame(features, robot_obs, "observation")
        else:
            observation = {k: v for k, v in frame.items() if k.startswith("observation.")}
        action = predict_action(
            observation, policy, torch.device("cpu"), preprocessor, postprocessor, use_amp=False,
            task="pick up the cube and place it in the bowl", robot_type=layout.robot_type,
        )  # fmt: skip
        actions.append(action.squeeze(0).numpy())
    return np.stack(actions)


def rollout_engine_actions(checkpoint: Path, layout_name: str, steps: int = 12) -> np.ndarray:
    """The same stream through `lerobot-rollout --strategy.type=base`'s inference engine
    (`SyncInferenceEngine`, default `--inference.type=sync`), which returns the action reordered to
    the robot's motor names."""
    import torch
    from lerobot.policies.factory import make_pre_post_processors
    from lerobot.rollout.inference.sync import SyncInferenceEngine
    from lerobot.utils.feature_utils import build_dataset_frame

    from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
    from tests.integration.layouts import dataset_features

    layout = LAYOUTS[layout_name]
    policy = GHCBCPolicy.from_pretrained(str(checkpoint))
    policy.eval()
    preprocessor, postprocessor = make_pre_post_processors(policy.config, pretrained_path=str(checkpoint))
    features = dataset_features(layout)
    engine = SyncInferenceEngine(
        policy, preprocessor, postprocessor, features, list(features["action"]["names"]),
        task="pick up the cube and place it in the bowl", device="cpu", robot_type=layout.robot_type,
    )  # fmt: skip
    engine.start()
    engine.reset()
    torch.manual_seed(0)
    actions = [
        engine.get_action(build_dataset_frame(features, robot_obs, "observation")).numpy()
        for robot_obs, _ in episode_frames(layout, seed=7, n=steps)
    ]
    engine.stop()
    return np.stack(actions)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(LAYOUTS))
def test_annotate_train_deploy(name, foreign_datasets, tmp_path):
    source = foreign_datasets[name]
    layout = LAYOUTS[name]
    done = annotate(source, tmp_path / "annotated", *user_annotate_args(name, source, tmp_path))
    flags = printed_train_flags(done.stdout)
    out = tmp_path / "train"
    run_cli("lerobot-train", *train_args(flags, out))
    checkpoint = out / "checkpoints" / "last" / "pretrained_model"
    config = json.loads((checkpoint / "config.json").read_text())
    assert config["type"] == "ghcbc" and config["gripper_index"] == layout.gripper_index
    info = json.loads((tmp_path / "annotated" / ANNOTATION_INFO).read_text())
    assert (config["gripper_close_threshold"], config["gripper_open_threshold"]) == (
        info["gripper_close_threshold"],
        info["gripper_open_threshold"],
    )
    if name == "so101":  # both cameras are vision tokens, the wrist one feeds the history
        from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig

        cfg = GHCBCConfig.from_pretrained(str(checkpoint))
        assert cfg.camera_keys == ["observation.images.front", "observation.images.wrist"]
        assert cfg.resolved_history_image_key == "observation.images.wrist"

    actions = drive_checkpoint(checkpoint, name)
    assert actions.shape == (12, layout.action_dim) and np.isfinite(actions).all()
    if name == "so101":  # lerobot-rollout's own engine gives the same actions, motor by motor
        np.testing.assert_allclose(rollout_engine_actions(checkpoint, name), actions, rtol=1e-5, atol=1e-5)
    # Unnormalised into the robot's units: the SO-101's joint targets are degrees, not z-scores.
    stats = json.loads((tmp_path / "annotated" / "meta" / "stats.json").read_text())["action"]
    low, high = np.asarray(stats["min"]), np.asarray(stats["max"])
    span = high - low
    assert ((actions > low - 3 * span) & (actions < high + 3 * span)).all()


@pytest.mark.slow
def test_policy_that_disagrees_with_the_dataset_stops_before_step_1(foreign_datasets, tmp_path):
    """Thresholds left at the paper's 0.6 / 0.4 on the SO-101 (0-100) dataset, or the gripper channel
    left at its default, fail while lerobot-train parses its command line: one line, the flag named."""
    source = foreign_datasets["so101"]
    done = annotate(source, tmp_path / "annotated", *user_annotate_args("so101", source, tmp_path))
    flags = printed_train_flags(done.stdout)
    cases = {
        "thresholds": ([f for f in flags if "threshold" not in f], "--policy.gripper_close_threshold="),
        "gripper_index": ([f for f in flags if "gripper_index" not in f], "--policy.gripper_index"),
    }
    for case, (argv, named) in cases.items():
        out = tmp_path / case
        proc = run_cli("lerobot-train", *train_args(argv, out), check=False)
        assert proc.returncode != 0, case
        line = last_line(proc)
        assert named in line and "Traceback" not in proc.stderr, (case, proc.stderr[-3000:])
        assert not (out / "checkpoints").exists()


@pytest.mark.slow
def test_wrong_gripper_index_in_range_stops_before_step_1(foreign_datasets, tmp_path):
    """The eef_pose dataset was segmented on channel 0; a policy told channel 3 (in range of every
    vector, so no shape check catches it) must stop while lerobot-train parses, naming the flag."""
    source = foreign_datasets["eef_pose"]
    done = annotate(source, tmp_path / "annotated", *LAYOUTS["eef_pose"].annotate_args)
    flags = [f for f in printed_train_flags(done.stdout) if not f.startswith("--policy.gripper_index=")]
    out = tmp_path / "train"
    proc = run_cli("lerobot-train", *train_args([*flags, "--policy.gripper_index=3"], out), check=False)
    assert proc.returncode != 0 and "--policy.gripper_index" in last_line(proc)
    assert not (out / "checkpoints").exists()
