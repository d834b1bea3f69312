"""Cost per env step of the external camera: ``--env.cameras=wrist`` vs ``wrist,external``, side by side.

    MUJOCO_GL=egl python benchmarks/camera_cost.py [--task sort] [--steps 200] [--rounds 5]

Both envs live in one process and are stepped in alternating blocks of ``--steps`` steps (the
same EE actions), so load on the machine hits both alike; prints the median ms per step of each
and their ratio. Only the observation renders differ (``render()``, the video view, is not called).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from lerobot_ghcbc.constants import TASKS


def block_ms(env, steps: int) -> float:
    """Milliseconds per step over ``steps`` steps of a smooth wobble around the home pose."""
    obs, _ = env.reset(seed=0)
    home = obs["ee_pose"][:7].copy()
    start = time.perf_counter()
    for t in range(steps):
        wobble = 0.08 * np.sin(2 * np.pi * t / 60)
        env.step(np.r_[home[:3] + np.array([wobble, wobble, -abs(wobble)]), home[3:], 0.0].astype(np.float32))
    return 1000 * (time.perf_counter() - start) / steps


def measure(task: str, steps: int, rounds: int) -> dict[str, float]:
    from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

    envs = {cams: SawyerEnv(task=task, cameras=cams) for cams in ("wrist", "wrist,external")}
    times: dict[str, list[float]] = {cams: [] for cams in envs}
    for env in envs.values():  # warm-up: renderers made, caches filled
        block_ms(env, 10)
    for _ in range(rounds):
        for cams, env in envs.items():
            times[cams].append(block_ms(env, steps))
    for env in envs.values():
        env.close()
    one, two = (statistics.median(times[c]) for c in envs)
    return {"wrist_ms_per_step": one, "wrist_external_ms_per_step": two, "ratio": two / one}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--task", choices=TASKS, default="sort")
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args(argv)
    result = measure(args.task, args.steps, args.rounds)
    print(
        f"{args.task}: wrist {result['wrist_ms_per_step']:.2f} ms/step, wrist+external "
        f"{result['wrist_external_ms_per_step']:.2f} ms/step, ratio {result['ratio']:.2f} "
        f"(median of {args.rounds} alternating blocks of {args.steps} steps)"
    )


if __name__ == "__main__":
    main()
