"""Running a sweep script of experiments/sweeps/ with a fake interpreter that records each command
it would run, so the script's own logic is tested without training anything."""

from __future__ import annotations

import os
import shlex
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SWEEPS = REPO / "experiments" / "sweeps"


def run_sweep(script: str, tmp_path: Path, **env: str) -> tuple[subprocess.CompletedProcess, list[list[str]]]:
    """Run `experiments/sweeps/<script>` with PYTHON a recorder; (the process, each recorded argv)."""
    calls = tmp_path / "calls"
    fake = tmp_path / "python"
    fake.write_text(f'#!/usr/bin/env bash\nprintf "%q " "$@" >> {calls}\necho >> {calls}\n')
    fake.chmod(0o755)
    full = {**os.environ, "PYTHON": str(fake), **env}
    done = subprocess.run(
        ["bash", str(SWEEPS / script)], env=full, capture_output=True, text=True, timeout=60
    )
    lines = calls.read_text().splitlines() if calls.exists() else []
    return done, [shlex.split(line) for line in lines]
