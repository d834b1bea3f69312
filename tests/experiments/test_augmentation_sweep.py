"""experiments/sweeps/augmentation.sh's own logic (no training): the flags each arm hands to
lerobot-train, and that LeRobot's own config parser and ImageTransforms turn the shift arm into a
random shift of the frame."""

from __future__ import annotations

from pathlib import Path

import draccus
import pytest
import torch
from lerobot.configs.default import DatasetConfig
from lerobot.transforms.transforms import ImageTransforms

from tests.experiments.sweep_helpers import run_sweep


def _train_flags(call: list[str]) -> list[str]:
    """The lerobot-train flags of a driver call (each `--train-flag KEY=VALUE` -> `--KEY=VALUE`)."""
    return [f"--{call[i + 1]}" for i, arg in enumerate(call) if arg == "--train-flag"]


def _transforms(flags: list[str]) -> ImageTransforms:
    dataset = draccus.parse(
        DatasetConfig, args=["--repo_id=local/x", *(f.replace("--dataset.", "--") for f in flags)]
    )
    return ImageTransforms(dataset.image_transforms)


def test_the_shift_arm_is_a_random_shift_that_keeps_the_frame_size(tmp_path: Path) -> None:
    done, calls = run_sweep(
        "augmentation.sh", tmp_path, AUG="shift", TASK="basketball", STAGES="train", SHIFT_PAD="8"
    )
    assert done.returncode == 0, done.stderr
    (call,) = calls
    assert call[:3] == ["-m", "experiments.reproduce", "train"]
    assert call[call.index("--runs-dir") + 1] == "outputs/augmentation/basketball_shift8"
    assert call[call.index("--confirm-episodes") + 1] == "0"  # validation seeds only
    tf = _transforms(_train_flags(call))
    frame = torch.rand(3, 120, 160)
    torch.manual_seed(0)
    outs = [tf(frame) for _ in range(8)]
    assert all(o.shape == frame.shape for o in outs)
    assert sum(not torch.equal(o, frame) for o in outs) >= 6  # almost every draw moves the frame
    # A shift, not a resample: some output row is an input row moved sideways by at most 8 px.
    o = next(o for o in outs if not torch.equal(o, frame))
    row = o[:, 60, 20:140]
    assert any(
        torch.equal(row, frame[:, r, 20 + dx : 140 + dx]) for r in range(52, 69) for dx in range(-8, 9)
    )
    # LeRobot hands a stacked history (T, C, H, W) over in one call: one shift for all its frames.
    stack = tf(frame.expand(4, -1, -1, -1).clone())
    assert all(torch.equal(stack[0], s) for s in stack[1:])


def test_the_lerobot_arm_is_lerobots_default_set_and_none_adds_nothing(tmp_path: Path) -> None:
    done, calls = run_sweep("augmentation.sh", tmp_path, AUG="lerobot", STAGES="train")
    assert done.returncode == 0, done.stderr
    flags = _train_flags(calls[0])
    assert flags == ["--dataset.image_transforms.enable=true"]
    assert set(_transforms(flags).transforms) == {
        "brightness",
        "contrast",
        "saturation",
        "hue",
        "sharpness",
        "affine",
    }
    (tmp_path / "none").mkdir()
    done, calls = run_sweep("augmentation.sh", tmp_path / "none", AUG="none", STAGES="train")
    assert done.returncode == 0 and _train_flags(calls[0]) == []
    assert "--eval-steps" not in calls[0]  # every checkpoint unless EVAL_STEPS names some


def test_eval_steps_and_norm_reach_the_driver_and_the_directory_name(tmp_path: Path) -> None:
    done, calls = run_sweep(
        "augmentation.sh",
        tmp_path,
        AUG="none",
        STAGES="evaluate",
        EVAL_STEPS="3000 6000",
        NORM="frozen_batch_norm",
    )
    assert done.returncode == 0, done.stderr
    (call,) = calls
    i = call.index("--eval-steps")
    assert call[i + 1 : i + 3] == ["3000", "6000"]
    assert call[call.index("--policy-flag") + 1] == "backbone_norm=frozen_batch_norm"
    assert call[call.index("--results-dir") + 1] == "results/augmentation/sort_none_frozen_batch_norm"
    # Another budget gets its own directories: a 6000-step run is never resumed to 15000 steps.
    done, calls = run_sweep("augmentation.sh", tmp_path, AUG="none", STAGES="train", STEPS="6000")
    assert calls[-1][calls[-1].index("--runs-dir") + 1] == "outputs/augmentation/sort_none_steps6000"


def test_beta_and_free_nats_reach_the_policy_and_name_the_run(tmp_path: Path) -> None:
    done, calls = run_sweep(
        "augmentation.sh",
        tmp_path,
        AUG="photometric",
        TASK="basketball",
        STAGES="train",
        NORM="frozen_batch_norm",
        STEPS="7500",
        BETA="0",
        FREE_NATS="0",
    )
    assert done.returncode == 0, done.stderr
    (call,) = calls
    flags = [call[i + 1] for i, arg in enumerate(call) if arg == "--policy-flag"]
    assert flags == ["backbone_norm=frozen_batch_norm", "kl_weight=0", "kl_free_nats=0"]
    assert call[call.index("--runs-dir") + 1] == (
        "outputs/augmentation/basketball_photometric_frozen_batch_norm_free0_beta0_steps7500"
    )


@pytest.mark.parametrize(
    "stage_env", [{"AUG": "crop"}, {"STAGES": "test"}, {"BETA": "0"}, {"FREE_NATS": "0.5"}]
)
def test_bad_input_fails_in_one_line_before_running_anything(
    tmp_path: Path, stage_env: dict[str, str]
) -> None:
    done, calls = run_sweep("augmentation.sh", tmp_path, **stage_env)
    assert done.returncode == 2 and calls == []
    (line,) = done.stderr.strip().splitlines()
    assert line.startswith("augmentation.sh: ")


def test_the_photometric_arm_reaches_the_suites_darkest_and_brightest_frames(tmp_path: Path) -> None:
    done, calls = run_sweep("augmentation.sh", tmp_path, AUG="photometric", TASK="basketball", STAGES="train")
    assert done.returncode == 0, done.stderr
    (call,) = calls
    assert call[call.index("--runs-dir") + 1] == "outputs/augmentation/basketball_photometric"
    tf = _transforms(_train_flags(call))
    assert set(tf.transforms) == {"brightness", "contrast", "gamma", "patches", "shadow"}
    frame = torch.full((3, 120, 160), 0.4)
    frame[:, :, 80:] = 0.5
    torch.manual_seed(0)
    means = [tf(frame).mean().item() / frame.mean().item() for _ in range(200)]
    # The dimmer scene's wrist frame is x0.54 as bright, the plain table's x1.40
    # (results/basketball_condition_frames.json): some draws go beyond each.
    assert min(means) < 0.54 and max(means) > 1.40
    assert all(tf(frame).shape == frame.shape for _ in range(4))
