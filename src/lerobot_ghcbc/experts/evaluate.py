"""Measure expert success and episode length: `python -m lerobot_ghcbc.experts.evaluate --task sort`.

Runs each task's expert on seeds `seed .. seed + num_seeds - 1` with a generous step limit (so the
lengths measured here can size the env's own limit) and merges the results into a JSON file.
"""

import argparse
import json
import time
from pathlib import Path

import numpy as np

from lerobot_ghcbc.constants import TASKS
from lerobot_ghcbc.experts import make_expert
from lerobot_ghcbc.experts.rollout import rollout
from lerobot_ghcbc.files import write_atomic

MEASURE_STEP_LIMIT = 400  # steps, well above any expert plan; success after it counts as failure


def evaluate_task(task: str, seeds: range, step_limit: int = MEASURE_STEP_LIMIT) -> dict:
    """Success rate, failed seeds and episode lengths (steps until success) of `task`'s expert."""
    from lerobot_ghcbc.envs.sawyer_env import STEP_LIMITS, SawyerEnv

    env = SawyerEnv(task=task, action_space="ee_pose", render_mode="rgb_array", max_episode_steps=step_limit)
    expert = make_expert(task)
    lengths, failed, max_joint_step = [], [], 0.0
    start = time.perf_counter()
    for seed in seeds:
        steps = 0
        for step in rollout(env, expert, seed):
            steps += 1
            joint_step = np.abs(step.next_obs["agent_pos"][:7] - step.obs["agent_pos"][:7]).max()
            max_joint_step = max(max_joint_step, float(joint_step))
        if step.info["is_success"]:
            lengths.append(steps)
        else:
            failed.append(seed)
    env.close()
    return {
        "num_seeds": len(seeds),
        "first_seed": seeds.start,
        "success_rate": len(lengths) / len(seeds),
        "failed_seeds": failed,
        "episode_length": {
            "mean": float(np.mean(lengths)) if lengths else None,
            "p95": float(np.percentile(lengths, 95)) if lengths else None,
            "max": int(max(lengths)) if lengths else None,
        },
        "env_step_limit": STEP_LIMITS[task],
        "max_joint_step_rad": max_joint_step,
        "seconds": time.perf_counter() - start,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", action="append", choices=TASKS, help="repeatable; default: all tasks")
    p.add_argument("--num-seeds", type=int, default=100)
    p.add_argument("--seed", type=int, default=0, help="first seed")
    p.add_argument("--output", type=Path, default=Path("results/expert_success.json"))
    args = p.parse_args(argv)
    results = json.loads(args.output.read_text()) if args.output.exists() else {}
    for task in args.task or TASKS:
        results[task] = evaluate_task(task, range(args.seed, args.seed + args.num_seeds))
        r = results[task]
        print(
            f"{task}: success {r['success_rate']:.0%} over {r['num_seeds']} seeds, failed {r['failed_seeds']}, "
            f"length mean {r['episode_length']['mean']} max {r['episode_length']['max']}, "
            f"max joint step {r['max_joint_step_rad']:.3f} rad, {r['seconds']:.0f} s"
        )
    write_atomic(args.output, json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
