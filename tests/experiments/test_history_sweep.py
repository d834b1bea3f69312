"""experiments/sweeps/history.sh's own logic (no training): what it runs for each stage."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "experiments" / "sweeps" / "history.sh"


def _run(tmp_path: Path, **env: str) -> tuple[subprocess.CompletedProcess, list[str]]:
    calls = tmp_path / "calls"
    fake = tmp_path / "python"  # records each command instead of running it
    fake.write_text(f'#!/usr/bin/env bash\necho "$*" >> {calls}\n')
    fake.chmod(0o755)
    full = {**os.environ, "PYTHON": str(fake), **env}
    done = subprocess.run(["bash", str(SCRIPT)], env=full, capture_output=True, text=True, timeout=60)
    return done, calls.read_text().splitlines() if calls.exists() else []


def test_the_latent_stage_measures_each_seed_once(tmp_path: Path) -> None:
    results = REPO / "results" / "history" / "basketball_free9.9_beta10_steps1"  # a tag no run uses
    assert not results.exists()
    try:
        results.mkdir(parents=True)
        (results / "latent_usage.json").write_text("{}")  # seed 1000 measured by an earlier run
        done, calls = _run(tmp_path, STAGES="latent", SEEDS="1000 1001", FREE_NATS="9.9", STEPS="1")
        assert done.returncode == 0, done.stderr
        assert "latent_usage.json exists, skipping" in done.stdout
        (call,) = calls
        assert "experiments.diagnostics.latent_usage" in call and "/basketball/ghcbc_seed1001 " in call
        assert call.endswith(f"--output {results.relative_to(REPO)}/latent_usage_seed1001.json")
    finally:
        shutil.rmtree(results, ignore_errors=True)


@pytest.mark.parametrize("history", ["cache", "EXACT"])
def test_a_bad_history_fails_in_one_line_before_running_anything(tmp_path: Path, history: str) -> None:
    done, calls = _run(tmp_path, HISTORY=history)
    assert done.returncode == 2 and calls == []
    assert done.stderr.strip().splitlines() == [
        f"history.sh: HISTORY={history} is not cached or exact; set HISTORY=cached or HISTORY=exact"
    ]
