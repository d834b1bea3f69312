"""experiments/sweeps/robustness.sh's own logic (no evaluation): the checkpoint and label of each call."""

from __future__ import annotations

import os
import shlex
import subprocess
from pathlib import Path

from tests.experiments.sweep_helpers import SWEEPS


def _run(tmp_path: Path, **env: str) -> tuple[subprocess.CompletedProcess, list[list[str]]]:
    calls = tmp_path / "calls"
    (tmp_path / "bin").mkdir(exist_ok=True)
    fake = tmp_path / "bin" / "lerobot-ghcbc-robustness"
    fake.write_text(f'#!/usr/bin/env bash\nprintf "%q " "$@" >> {calls}\necho >> {calls}\n')
    fake.chmod(0o755)
    full = {**os.environ, "BIN": str(tmp_path / "bin"), "ROOT": str(tmp_path / "runs"), **env}
    done = subprocess.run(
        ["bash", str(SWEEPS / "robustness.sh")], env=full, capture_output=True, text=True, timeout=60
    )
    lines = calls.read_text().splitlines() if calls.exists() else []
    return done, [shlex.split(line) for line in lines]


def test_each_run_is_labelled_by_task_policy_variant_seed_and_step(tmp_path: Path) -> None:
    for run, step in (("ghcbc", "007500"), ("row1_seed1002", "013500")):
        (tmp_path / "runs" / "basketball" / run / "checkpoints" / step / "pretrained_model").mkdir(
            parents=True
        )
    done, calls = _run(tmp_path, RUNS="ghcbc:007500 row1_seed1002:013500", VARIANT="beta0_steps7500")
    assert done.returncode == 0, done.stderr
    labels = [c[c.index("--label") + 1] for c in calls]
    assert labels == [
        "basketball_ghcbc_beta0_steps7500_seed1000_step7500",
        "basketball_row1_beta0_steps7500_seed1002_step13500",
    ]
    assert calls[0][calls[0].index("--seed") + 1] == "200000"  # test seeds: chosen on validation before
    assert calls[0][calls[0].index("--output") + 1] == "results/robustness.json"
    # Validation seeds choose a recipe: their own table, never the test-seed one.
    done, calls = _run(tmp_path, RUNS="ghcbc:007500", SEED="100000")
    assert done.returncode == 0, done.stderr
    assert calls[-1][calls[-1].index("--output") + 1] == "results/robustness_validation.json"
    assert calls[-1][calls[-1].index("--eval-root") + 1] == "outputs/robustness_validation"
    done, calls = _run(tmp_path, RUNS="ghcbc:007500")
    assert (
        done.returncode == 0
        and calls[-1][calls[-1].index("--label") + 1] == "basketball_ghcbc_seed1000_step7500"
    )
    assert "--conditions" not in calls[-1]  # every condition by default
    # A subset, so that one suite can be split over calls side by side under one label.
    done, calls = _run(tmp_path, RUNS="ghcbc:007500", CONDITIONS="default table_plain")
    assert done.returncode == 0, done.stderr
    assert calls[-1][calls[-1].index("--conditions") :] == ["--conditions", "default", "table_plain"]


def test_a_missing_checkpoint_or_a_bad_variant_fails_in_one_line_before_running_anything(
    tmp_path: Path,
) -> None:
    (tmp_path / "runs" / "basketball" / "ghcbc" / "checkpoints" / "007500" / "pretrained_model").mkdir(
        parents=True
    )
    for env, argument in (
        ({"RUNS": "ghcbc:009000"}, "RUNS"),
        ({"RUNS": "ghcbc:007500", "VARIANT": "beta 0"}, "VARIANT"),
        ({"RUNS": "ghcbc"}, "RUNS"),
        ({"RUNS": "ghcbc:007500", "SEED": "100000", "OUT": "results/robustness.json"}, "OUT"),
    ):
        done, calls = _run(tmp_path, **env)
        assert done.returncode == 2 and calls == []
        (line,) = done.stderr.strip().splitlines()
        assert line.startswith(f"{argument}: ")
