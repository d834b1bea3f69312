"""How far does each robustness condition move the wrist frame from the default scene's?

    python -m experiments.diagnostics.condition_frames --task basketball --output results/basketball_condition_frames.json

The ranges of a photometric augmentation (experiments/sweeps/augmentation.sh, AUG=photometric) are
meant to cover what the suite's lighting and table conditions do to the policy's input. For every
condition of `lerobot-ghcbc-robustness` this renders the first wrist frame of the same validation
seeds and reports its mean brightness and contrast (pixel standard deviation) as ratios to the
default scene's, per seed and summarised: ColorJitter's `brightness` scales the mean by its factor
and `contrast` the deviation, so a ratio outside a range is a condition that range cannot imitate.
"""

from __future__ import annotations

import argparse
import datetime
import json
import platform
from pathlib import Path

import numpy as np

from experiments.reproduce.common import VAL_SEED
from lerobot_ghcbc.envs.sawyer_env import SawyerEnv
from lerobot_ghcbc.evaluation.robustness import CONDITIONS, applies
from lerobot_ghcbc.files import write_atomic
from lerobot_ghcbc.world import TASKS


def wrist_frames(task: str, seeds: list[int], overrides: dict) -> list[np.ndarray]:
    """The wrist camera's first frame of each seed under `overrides` (float, 0..255), one world."""
    env = SawyerEnv(task=task, action_space="ee_pose", **overrides)
    try:
        return [np.asarray(env.reset(seed=s)[0]["pixels"]["wrist"], dtype=np.float64) for s in seeds]
    finally:
        env.close()


def measure(task: str, seeds: list[int]) -> dict:
    frames = {name: wrist_frames(task, seeds, o) for name, o in CONDITIONS.items() if applies(name, task)}
    base = frames["default"]
    rows = {}
    for name, imgs in frames.items():
        brightness = [f.mean() / b.mean() for f, b in zip(imgs, base, strict=True)]
        contrast = [f.std() / b.std() for f, b in zip(imgs, base, strict=True)]
        rows[name] = {
            "brightness_ratio": {
                "mean": float(np.mean(brightness)),
                "min": float(np.min(brightness)),
                "max": float(np.max(brightness)),
            },
            "contrast_ratio": {
                "mean": float(np.mean(contrast)),
                "min": float(np.min(contrast)),
                "max": float(np.max(contrast)),
            },
            "per_seed": [
                {"seed": s, "mean": float(f.mean()), "std": float(f.std())}
                for s, f in zip(seeds, imgs, strict=True)
            ],
        }
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", choices=TASKS, required=True)
    parser.add_argument("--episodes", type=int, default=10, help="validation seeds from 100000 (default 10)")
    parser.add_argument("--output", type=Path, required=True, help="JSON file to write")
    args = parser.parse_args(argv)
    if args.episodes < 1:
        parser.error(f"--episodes {args.episodes} is below 1; pass at least 1")
    seeds = list(range(VAL_SEED, VAL_SEED + args.episodes))
    record = {
        "command": f"python -m experiments.diagnostics.condition_frames --task {args.task} --episodes {args.episodes} --output {args.output}",
        "date": datetime.date.today().isoformat(),
        "hardware": f"{platform.machine()}, CPU only",
        "task": args.task,
        "camera": "wrist, first frame after reset",
        "seeds": [seeds[0], seeds[-1]],
        "conditions": measure(args.task, seeds),
    }
    write_atomic(args.output, json.dumps(record, indent=2) + "\n")
    for name, row in record["conditions"].items():
        b, c = row["brightness_ratio"], row["contrast_ratio"]
        print(
            f"{name:26s} brightness x{b['mean']:.2f} ({b['min']:.2f}-{b['max']:.2f})  contrast x{c['mean']:.2f} ({c['min']:.2f}-{c['max']:.2f})"
        )


if __name__ == "__main__":
    main()
