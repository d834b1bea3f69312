"""experiments/sweeps/history.sh's own logic (no training): what it runs for each stage."""

from __future__ import annotations

import shlex
import shutil
from pathlib import Path

import pytest

from tests.experiments.sweep_helpers import REPO, run_sweep


def test_the_latent_stage_measures_each_seed_once(tmp_path: Path) -> None:
    results = REPO / "results" / "history" / "basketball_free9.9_beta10_steps1"  # a tag no run uses
    assert not results.exists()
    try:
        results.mkdir(parents=True)
        (results / "latent_usage.json").write_text("{}")  # seed 1000 measured by an earlier run
        done, calls = run_sweep(
            "history.sh", tmp_path, STAGES="latent", SEEDS="1000 1001", FREE_NATS="9.9", STEPS="1"
        )
        assert done.returncode == 0, done.stderr
        assert "latent_usage.json exists, skipping" in done.stdout
        (argv,) = calls
        call = shlex.join(argv)
        assert "experiments.diagnostics.latent_usage" in call and "/basketball/ghcbc_seed1001 " in call
        assert call.endswith(f"--output {results.relative_to(REPO)}/latent_usage_seed1001.json")
    finally:
        shutil.rmtree(results, ignore_errors=True)


@pytest.mark.parametrize("history", ["cache", "EXACT"])
def test_a_bad_history_fails_in_one_line_before_running_anything(tmp_path: Path, history: str) -> None:
    done, calls = run_sweep("history.sh", tmp_path, HISTORY=history)
    assert done.returncode == 2 and calls == []
    assert done.stderr.strip().splitlines() == [
        f"history.sh: HISTORY={history} is not cached or exact; set HISTORY=cached or HISTORY=exact"
    ]
