"""``lerobot-ghcbc-blind-floor``: the success a policy gets without looking, the floor of every results table.

Replays the demos' mean trajectory, open loop, on the evaluation seeds (lerobot-eval's ``--seed S``
runs episodes on seeds S, S + 1, ...). The mean is taken step by step over the demos' actions, each
demo held at its last action after it ends; EE quaternions are sign-aligned before averaging and
renormalised. A policy that scores near this floor has learnt the average motion, not the scene.

    lerobot-ghcbc-blind-floor --root data/push_button_ee_pose --task push_button --n-episodes 50 \\
        --seed 100000 --output results/blind_floor.json
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path
from typing import Any

import numpy as np

from lerobot_ghcbc.constants import ACTION, RECORDING_INFO
from lerobot_ghcbc.envs.outcomes import SUCCESS
from lerobot_ghcbc.errors import HelpFormatter, fail
from lerobot_ghcbc.evaluation.failures import count
from lerobot_ghcbc.files import write_atomic
from lerobot_ghcbc.world import TASKS, action_space_of, check_choice

logger = logging.getLogger(__name__)
QUAT = slice(3, 7)  # the quaternion channels of an ee_pose action


def load_demo_actions(root: str | Path) -> tuple[list[np.ndarray], str, str | None]:
    """(per-episode (T, 8) actions, action space, recorded task or None) of a LeRobotDataset at ``root``."""
    from lerobot.datasets import LeRobotDataset

    root = Path(root)
    dataset = LeRobotDataset("local/blind_floor", root=root, video_backend="pyav")
    space = action_space_of(dataset.meta.features[ACTION].get("names"))
    if space is None:
        raise ValueError(
            f"{root}: action names {dataset.meta.features[ACTION].get('names')} are neither the joint nor the "
            "ee_pose layout of a Sawyer dataset (lerobot-ghcbc-record)"
        )
    table = dataset.hf_dataset.select_columns([ACTION, "episode_index"]).with_format("numpy")[:]
    actions, episodes = np.asarray(table[ACTION], dtype=np.float64), np.asarray(table["episode_index"])
    demos = [actions[episodes == e] for e in np.unique(episodes)]
    recording = root / RECORDING_INFO
    task = json.loads(recording.read_text()).get("task") if recording.exists() else None
    return demos, space, task


def mean_trajectory(demos: list[np.ndarray], action_space: str) -> np.ndarray:
    """(T_max, 8) float32 step-wise mean of the demos' actions, each held at its last action."""
    length = max(len(d) for d in demos)
    stacked = np.stack([np.concatenate([d, np.repeat(d[-1:], length - len(d), axis=0)]) for d in demos])
    if action_space == "ee_pose":  # q and -q are one rotation: align signs to the first demo before averaging
        reference = stacked[:1, :, QUAT]
        sign = np.where(np.sum(stacked[:, :, QUAT] * reference, axis=-1, keepdims=True) < 0, -1.0, 1.0)
        stacked[:, :, QUAT] *= sign
    mean = stacked.mean(axis=0)
    if action_space == "ee_pose":
        mean[:, QUAT] /= np.linalg.norm(mean[:, QUAT], axis=-1, keepdims=True)
    return mean.astype(np.float32)


def replay(
    task: str,
    action_space: str,
    trajectory: np.ndarray,
    seeds: range,
    episode_length: int | None = None,
) -> list[dict[str, Any]]:
    """Run ``trajectory`` open loop (holding its last action) on each seed; one outcome record each."""
    from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

    env = SawyerEnv(task=task, action_space=action_space, max_episode_steps=episode_length)
    records = []
    try:
        for seed in seeds:
            env.reset(seed=seed)
            for t in range(env.max_episode_steps):
                _, _, terminated, truncated, info = env.step(trajectory[min(t, len(trajectory) - 1)])
                if terminated or truncated:
                    break
            records.append({"seed": seed, "task": task, "outcome": info["outcome"], "steps": t + 1})
    finally:
        env.close()
    return records


def blind_floor(
    root: str | Path,
    n_episodes: int,
    seed: int,
    task: str | None = None,
    episode_length: int | None = None,
) -> dict[str, Any]:
    """The blind floor of the demos at ``root`` on seeds ``seed .. seed + n_episodes - 1``."""
    demos, space, recorded_task = load_demo_actions(root)
    if task is None:
        if recorded_task is None:
            raise ValueError(f"{root} has no {RECORDING_INFO} naming its task: pass --task")
        task = recorded_task
    check_choice("--task", task, TASKS)
    if recorded_task and recorded_task != task:
        logger.warning("the demos at %s are of task %r, replayed on --task %s", root, recorded_task, task)
    trajectory = mean_trajectory(demos, space)
    records = replay(task, space, trajectory, range(seed, seed + n_episodes), episode_length)
    successes = [r["outcome"] == SUCCESS for r in records]
    return {
        "task": task,
        "dataset": str(Path(root)),
        "action_space": space,
        "n_demos": len(demos),
        "trajectory_steps": len(trajectory),
        "seed": seed,
        "n_episodes": n_episodes,
        "pc_success": 100.0 * float(np.mean(successes)),
        "successes": successes,
        "failures": count(records),
    }


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="lerobot-ghcbc-blind-floor",
        description="Success of the demos' mean trajectory replayed without observations (the blind floor).",
        formatter_class=HelpFormatter,
    )
    p.add_argument("--root", type=Path, required=True, help="the demo dataset (lerobot-ghcbc-record --root)")
    p.add_argument("--task", default=None, help=f"one of: {', '.join(TASKS)} (default: the dataset's)")
    p.add_argument("--n-episodes", type=int, default=50, help="evaluation episodes")
    p.add_argument("--seed", type=int, default=100000, help="first seed, as lerobot-eval --seed")
    p.add_argument("--episode-length", type=int, default=None, help="default: the env's per-task limit")
    p.add_argument(
        "--output",
        type=Path,
        default=Path("results/blind_floor.json"),
        help="JSON file; the result is stored under its task, other tasks' entries are kept",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    prog = "lerobot-ghcbc-blind-floor"
    if args.n_episodes < 1:
        return fail(prog, f"--n-episodes must be >= 1, got {args.n_episodes}")
    if not (args.root / "meta" / "info.json").exists():
        return fail(prog, f"--root {args.root} is not a LeRobotDataset (no meta/info.json)")
    try:
        result = blind_floor(args.root, args.n_episodes, args.seed, args.task, args.episode_length)
    except ValueError as e:
        return fail(prog, e)
    results = json.loads(args.output.read_text()) if args.output.exists() else {}
    results[result["task"]] = result
    write_atomic(args.output, json.dumps(results, indent=2) + "\n")
    failures = ", ".join(f"{k} {v}" for k, v in result["failures"].items() if v)
    print(
        f"blind floor of {result['task']} ({result['n_demos']} demos, {result['action_space']}): "
        f"{result['pc_success']:.0f} % over {result['n_episodes']} episodes from seed {result['seed']}"
        f"{'; failures: ' + failures if failures else ''} -> {args.output}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
