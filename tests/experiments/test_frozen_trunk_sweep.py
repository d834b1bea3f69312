"""experiments/sweeps/frozen_trunk.sh's own logic (no training): what it hands the driver, and the
one-line refusals of bad input."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.experiments.sweep_helpers import run_sweep


@pytest.fixture
def checkpoint(tmp_path: Path) -> Path:
    ckpt = tmp_path / "stage1" / "checkpoints" / "006000" / "pretrained_model"
    ckpt.mkdir(parents=True)
    (ckpt / "config.json").write_text("{}")
    (ckpt / "model.safetensors").write_bytes(b"")
    return ckpt


def test_the_frozen_stage_starts_from_the_checkpoint_in_its_own_directories(
    tmp_path: Path, checkpoint: Path
) -> None:
    done, calls = run_sweep(
        "frozen_trunk.sh",
        tmp_path,
        FROM=str(checkpoint),
        TAG="none6000",
        STEPS="3000",
        EVAL_STEPS="1200 3000",
    )
    assert done.returncode == 0, done.stderr
    assert [c[2] for c in calls] == ["train", "evaluate", "collect"]
    for call in calls:
        assert call[call.index("--init-from") + 1] == str(checkpoint)
        assert call[call.index("--policy-flag") + 1] == "freeze_backbone=true"
        assert (
            call[call.index("--runs-dir") + 1] == "outputs/frozen_trunk/basketball_none6000_frozen_steps3000"
        )
        assert (
            call[call.index("--results-dir") + 1]
            == "results/frozen_trunk/basketball_none6000_frozen_steps3000"
        )
        assert call[call.index("--confirm-episodes") + 1] == "0"  # validation seeds only
        assert call[call.index("--steps") + 1] == "3000"
        assert call[call.index("--eval-steps") + 1 :][:2] == ["1200", "3000"]


def test_a_baseline_gets_the_same_stage(tmp_path: Path, checkpoint: Path) -> None:
    done, calls = run_sweep(
        "frozen_trunk.sh",
        tmp_path,
        FROM=str(checkpoint),
        TAG="photometric7500",
        POLICY="row1",
        STAGES="train",
    )
    assert done.returncode == 0, done.stderr
    (call,) = calls
    assert call[call.index("--policies") + 1] == "row1"
    assert call[call.index("--init-from") + 1] == str(checkpoint)


def test_the_control_trains_the_trunk_in_directories_of_its_own(tmp_path: Path, checkpoint: Path) -> None:
    done, calls = run_sweep(
        "frozen_trunk.sh", tmp_path, FROM=str(checkpoint), TAG="none6000", FREEZE="false", STAGES="train"
    )
    assert done.returncode == 0, done.stderr
    (call,) = calls
    assert call[call.index("--policy-flag") + 1] == "freeze_backbone=false"
    assert call[call.index("--runs-dir") + 1] == "outputs/frozen_trunk/basketball_none6000_trained_steps6000"


def test_a_constant_rate_trains_in_directories_of_its_own(tmp_path: Path, checkpoint: Path) -> None:
    done, calls = run_sweep(
        "frozen_trunk.sh",
        tmp_path,
        FROM=str(checkpoint),
        TAG="cosine30000_12000",
        FREEZE="false",
        LR="2e-5",
        SAVE_FREQ="1500",
        STAGES="train",
    )
    assert done.returncode == 0, done.stderr
    (call,) = calls
    assert call[call.index("--save-freq") + 1] == "1500"
    flags = [call[i + 1] for i, arg in enumerate(call) if arg == "--policy-flag"]
    assert flags == [
        "freeze_backbone=false",
        "optimizer_lr=2e-5",
        "optimizer_lr_backbone=2e-5",
        "scheduler=constant",
    ]
    assert (
        call[call.index("--runs-dir") + 1]
        == "outputs/frozen_trunk/basketball_cosine30000_12000_trained_lr2e-5_steps6000"
    )


@pytest.mark.parametrize(
    "env, message",
    [
        ({"FROM": "", "TAG": "x"}, "FROM=<unset> is not a GHCBC checkpoint"),
        ({"FROM": "/nowhere", "TAG": "x"}, "FROM=/nowhere is not a GHCBC checkpoint"),
        ({"TAG": "a b"}, "TAG=a b must name the stage-1 run"),
        ({"TAG": "x", "FREEZE": "yes"}, "FREEZE=yes is not true or false"),
        ({"TAG": "x", "LR": "fast"}, "LR=fast is not a learning rate"),
        ({"TAG": "x", "STAGES": "test"}, "STAGES=test reaches the test seeds"),
        ({"TAG": "x", "STAGES": "train test", "CHOSEN": "yes"}, "set CHOSEN=1 only for the recipe chosen"),
        ({"TAG": "x", "STAGES": "test empty", "CHOSEN": "1", "POLICY": "row1"}, "not POLICY=row1"),
    ],
)
def test_bad_input_is_refused_in_one_line(tmp_path: Path, checkpoint: Path, env: dict, message: str) -> None:
    done, calls = run_sweep("frozen_trunk.sh", tmp_path, **{"FROM": str(checkpoint), **env})
    assert done.returncode == 2 and calls == []
    assert message in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_a_chosen_recipe_is_tested_without_z0_then_against_an_empty_history(
    tmp_path: Path, checkpoint: Path
) -> None:
    done, calls = run_sweep(
        "frozen_trunk.sh", tmp_path, FROM=str(checkpoint), TAG="none6000", STAGES="test empty", CHOSEN="1"
    )
    # The test goes to the driver without its z = 0 tests; the empty stage then reads the summary,
    # which the recording python cannot, so it stops there in one line naming what to run first.
    assert done.returncode == 2
    test, summary_read = calls
    assert test[:3] == ["-m", "experiments.reproduce", "test"] and "--no-prior-test" in test
    assert test[test.index("--runs-dir") + 1] == "outputs/frozen_trunk/basketball_none6000_frozen_steps6000"
    assert summary_read[:2] == ["-", "results/frozen_trunk/basketball_none6000_frozen_steps6000/summary.json"]
    assert done.stderr.strip().splitlines() == [
        "empty_history.sh: no tested checkpoint of seed 1000 in "
        "results/frozen_trunk/basketball_none6000_frozen_steps6000/summary.json; run the test and collect stages first"
    ]
