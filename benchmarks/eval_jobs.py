"""Evaluations one at a time on every core, or several side by side on a share each (the driver's
``--eval-jobs``): episodes per minute of the machine, measured in one run.

    MUJOCO_GL=egl python -m benchmarks.eval_jobs --policy-path RUN/checkpoints/003000/pretrained_model \
        --task basketball [--episodes 6] [--jobs 2] [--output results/eval_jobs.json]

Arm A runs ``lerobot-eval`` on ``--episodes`` episodes with torch's default threads; arm B runs
``--jobs`` copies of the same command at once, each with ``OMP_NUM_THREADS = cores / jobs`` and
its own output folder, so B does ``jobs`` times the work. Same checkpoint, seeds and env, so the
episodes themselves are alike; the ratio (B's episodes per minute over A's) is what ``--eval-jobs``
buys. Alone on the machine only: another CPU-heavy job distorts both arms.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def eval_command(policy: Path, task: str, episodes: int, out: Path) -> list[str]:
    exe = Path(sys.executable).with_name("lerobot-eval")
    return [
        str(exe) if exe.exists() else "lerobot-eval",
        f"--policy.path={policy}",
        "--policy.device=cpu",
        "--env.type=ghcbc_sawyer",
        f"--env.task={task}",
        f"--eval.n_episodes={episodes}",
        f"--eval.batch_size={min(2, episodes)}",
        "--seed=100000",
        f"--output_dir={out}",
    ]


def timed(commands: list[list[str]], threads: int | None) -> float:
    """Seconds until every command, started together, has finished."""
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "HF_HUB_OFFLINE": "1"}
    if threads:
        env |= {"OMP_NUM_THREADS": str(threads), "MKL_NUM_THREADS": str(threads)}
    start = time.perf_counter()
    procs = [
        subprocess.Popen(c, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for c in commands
    ]
    if failed := [c for c, p in zip(commands, procs, strict=True) if p.wait() != 0]:
        raise SystemExit(f"lerobot-eval failed: {' '.join(failed[0])}")
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy-path", type=Path, required=True, help="a checkpoint's pretrained_model folder")
    p.add_argument("--task", default="basketball")
    p.add_argument("--episodes", type=int, default=6, help="episodes per lerobot-eval")
    p.add_argument("--jobs", type=int, default=2, help="evaluations side by side in arm B")
    p.add_argument("--output", type=Path, default=None, help="JSON file to write (default: print only)")
    a = p.parse_args(argv)
    if not (a.policy_path / "config.json").is_file():
        p.error(f"--policy-path {a.policy_path}: no config.json; pass a checkpoint's pretrained_model folder")
    if a.episodes <= 0 or a.jobs < 2:
        p.error(f"--episodes must be > 0 and --jobs >= 2, got {a.episodes} and {a.jobs}")
    cores = os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as tmp:
        one = timed([eval_command(a.policy_path, a.task, a.episodes, Path(tmp) / "one")], None)
        many = [eval_command(a.policy_path, a.task, a.episodes, Path(tmp) / f"job{i}") for i in range(a.jobs)]
        side_by_side = timed(many, max(1, cores // a.jobs))
    rate_one, rate_many = 60 * a.episodes / one, 60 * a.episodes * a.jobs / side_by_side
    result = {
        "date": dt.date.today().isoformat(),
        "hardware": f"{cores} cores, {platform.machine()}, CPU only",
        "command": " ".join(
            ["python -m benchmarks.eval_jobs", *(argv if argv is not None else sys.argv[1:])]
        ),
        "task": a.task,
        "episodes_per_eval": a.episodes,
        "one_eval_all_threads": {"seconds": round(one, 1), "episodes_per_min": round(rate_one, 2)},
        f"{a.jobs}_evals_side_by_side": {
            "threads_each": max(1, cores // a.jobs),
            "seconds": round(side_by_side, 1),
            "episodes_per_min": round(rate_many, 2),
        },
        "ratio": round(rate_many / rate_one, 2),
    }
    print(json.dumps(result, indent=1))
    if a.output:
        a.output.write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
