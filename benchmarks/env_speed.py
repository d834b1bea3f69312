"""Env steps/s per task and lighting (physics + IK + one wrist render per step), one process.

    MUJOCO_GL=egl python benchmarks/env_speed.py [--steps 200] [--out results/env_speed.json]

The action wanders smoothly around the home pose so IK and contacts do real work.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

from lerobot_ghcbc.constants import TASKS
from lerobot_ghcbc.envs.sawyer_env import LIGHTINGS, SawyerEnv


def steps_per_second(task: str, lighting: str, action_space: str, steps: int) -> float:
    env = SawyerEnv(task=task, action_space=action_space, lighting=lighting)
    obs, info = env.reset(seed=0)
    home_pose, home_joints = obs["ee_pose"].copy(), info["joint_action"].copy()
    env.step(
        info["joint_action"] if action_space == "joint" else np.r_[home_pose[:7], 0.0].astype(np.float32)
    )
    start = time.perf_counter()
    for t in range(steps):
        wobble = 0.08 * np.sin(2 * np.pi * t / 60)
        if action_space == "joint":
            action = home_joints + np.r_[wobble, wobble, 0, -wobble, 0, wobble, 0, 0].astype(np.float32)
        else:
            action = np.r_[
                home_pose[:3] + np.array([wobble, wobble, -abs(wobble)]), home_pose[3:7], 0.0
            ].astype(np.float32)
        env.step(action)
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--out", type=Path, default=Path("results/env_speed.json"))
    args = parser.parse_args()
    rows = []
    for task in TASKS:
        for lighting in LIGHTINGS:
            for action_space in ("ee_pose", "joint"):
                sps = steps_per_second(task, lighting, action_space, args.steps)
                rows.append(
                    {
                        "task": task,
                        "lighting": lighting,
                        "action_space": action_space,
                        "steps_per_s": round(sps, 1),
                    }
                )
                print(f"{task:12s} {lighting:8s} {action_space:8s} {sps:7.1f} steps/s")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    result = {
        "image": [120, 160],
        "steps": args.steps,
        "machine": platform.processor() or platform.machine(),
        "rows": rows,
    }
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
