"""Wall time of the quick test tier on one core, on every core (pytest-xdist), and as the README's
quick command runs it (bootstrap check, ruff, then every core), one after the other.

    python -m benchmarks.test_times      # ~6 min on 2 cores; writes results/test_times.json

Run it alone: a training beside it slows both tiers unevenly.
"""

from __future__ import annotations

import datetime as dt
import json
import os
import re
import subprocess
import sys
import time

from benchmarks.run_all import PY, REPO

ENV = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "HF_HUB_OFFLINE": "1",
       "HF_DATASETS_OFFLINE": "1", "WANDB_MODE": "disabled"}  # fmt: skip
PYTEST = [PY, "-m", "pytest", "-q", "-p", "no:cacheprovider"]
TIERS = {
    "quick, one process": [*PYTEST, "-m", "not slow"],
    "quick, -n auto": [*PYTEST, "-m", "not slow", "-n", "auto"],
    "`bash scripts/run_tests.sh --quick`": [
        "bash",
        "scripts/run_tests.sh",
        "--quick",
        "-q",
        "-p",
        "no:cacheprovider",
    ],
}


def run(cmd: list[str]) -> dict:
    start = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=ENV, cwd=REPO)
    seconds = time.perf_counter() - start
    tail = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else proc.stderr[-500:]
    counts = {k: int(n) for n, k in re.findall(r"(\d+) (passed|failed|error)", tail)}
    return {
        "command": " ".join(["python", *cmd[1:]] if cmd[0] == PY else cmd),
        "seconds": round(seconds, 1),
        "exit_code": proc.returncode,
        **counts,
    }


def main() -> None:
    rows = {label: run(cmd) for label, cmd in TIERS.items()}
    serial, parallel = rows["quick, one process"]["seconds"], rows["quick, -n auto"]["seconds"]
    report = {
        "what": "wall time of the quick tier (-m 'not slow'): pytest in one process, with pytest-xdist -n auto, and "
        "the README's quick command (bootstrap check, ruff, pytest -n auto)",
        "command": "python -m benchmarks.test_times",
        "date": dt.datetime.now().isoformat(timespec="minutes"),
        "hardware": f"{os.cpu_count()} CPU cores, no GPU; alone",
        "tiers": rows,
        "speedup": round(serial / parallel, 2),
    }
    out = REPO / "results" / "test_times.json"
    out.with_suffix(".partial").write_text(json.dumps(report, indent=1) + "\n")
    out.with_suffix(".partial").replace(out)
    print(json.dumps(report, indent=1))
    sys.exit(0 if all(r["exit_code"] == 0 for r in rows.values()) else 1)


if __name__ == "__main__":
    main()
