"""Wall time of the quick test tier on one core and on every core (pytest-xdist), one after the other.

    python -m benchmarks.test_times      # ~5 min on 2 cores; writes results/test_times.json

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
TIERS = {"quick, one process": ["-m", "not slow"], "quick, -n auto": ["-m", "not slow", "-n", "auto"]}


def run(args: list[str]) -> dict:
    start = time.perf_counter()
    proc = subprocess.run([PY, "-m", "pytest", "-q", "-p", "no:cacheprovider", *args],
                          capture_output=True, text=True, env=ENV, cwd=REPO)  # fmt: skip
    seconds = time.perf_counter() - start
    tail = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else proc.stderr[-500:]
    counts = {k: int(n) for n, k in re.findall(r"(\d+) (passed|failed|error)", tail)}
    return {"args": args, "seconds": round(seconds, 1), "exit_code": proc.returncode, **counts}


def main() -> None:
    rows = {label: run(args) for label, args in TIERS.items()}
    serial, parallel = rows["quick, one process"]["seconds"], rows["quick, -n auto"]["seconds"]
    report = {
        "what": "wall time of the quick tier's pytest (-m 'not slow', as `bash scripts/run_tests.sh --quick` runs it "
        "after ruff), one process vs pytest-xdist -n auto",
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
