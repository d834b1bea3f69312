"""Time `lerobot-ghcbc-record` on 50 episodes per task; writes results/record_speed.json.

MUJOCO_GL=egl python benchmarks/record_speed.py [--num-episodes 50] [--task sort ...]
"""

import argparse
import json
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

from lerobot_ghcbc.constants import TASKS
from lerobot_ghcbc.datasets.record import RecordConfig, record


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", action="append", choices=TASKS, help="repeatable; default: all tasks")
    p.add_argument("--num-episodes", type=int, default=50)
    p.add_argument("--images", default="video", choices=("video", "png"))
    p.add_argument("--output", type=Path, default=Path("results/record_speed.json"))
    args = p.parse_args()
    results = {
        "date": time.strftime("%Y-%m-%d"),
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores",
        "command": f"python benchmarks/record_speed.py --num-episodes {args.num_episodes} --images {args.images}",
        "tasks": {},
    }
    tmp = Path(tempfile.mkdtemp(prefix="record_speed-"))
    try:
        for task in args.task or TASKS:
            summary = record(
                RecordConfig(task=task, root=tmp / task, num_episodes=args.num_episodes, images=args.images)
            )
            summary["episodes_per_s"] = summary["episodes"] / summary["seconds"]
            summary.pop("root")
            results["tasks"][task] = summary
            print(
                f"{task}: {summary['episodes']} episodes, {summary['frames']} frames in {summary['seconds']:.1f} s "
                f"({summary['episodes_per_s']:.2f} ep/s), {summary['size_mb']:.1f} MB"
            )
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
