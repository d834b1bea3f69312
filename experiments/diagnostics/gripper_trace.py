"""What does a policy command at the goal? Per-step gripper trace of evaluated basketball/sort episodes.

    python -m experiments.diagnostics.gripper_trace --policy outputs/reproduce/basketball/ghcbc/checkpoints/013500/pretrained_model \
        --task basketball --seed 100020 --episodes 40

Runs the checkpoint through LeRobot's own ``lerobot_eval.rollout`` (one env, the same processors as
``lerobot-eval``) and records, every step: the gripper command sent to the env (the ensembled or
queued action), the gripper channel of the newest predicted chunk (its first step and its minimum),
the policy's own gripper state g_ref where it keeps one (GHCBC), whether the fingers pinch the object,
whether it is over the goal, and how far the hand moved since the previous step. Per episode it reports
the outcome, when the object first came over the goal while held, and, from then on, the lowest
command sent and the lowest value any newest chunk predicted: a policy that hovers with the lowest
prediction near 1 never "wants" to open; one whose chunks predict the opening but whose sent command
stays high is held closed by the ensemble. Demos' timing beside it: their release step and how long
they rest over the goal first (``--root``). Use validation seeds (the test seeds start at 200000).
Writes --output (JSON).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from lerobot_ghcbc.segments import DEFAULT_OPEN_THRESHOLD
from lerobot_ghcbc.world import TASKS

GRIP = -1  # the gripper command is the last action channel in both action spaces
MOVING_MM = 1.0  # a recorded EE target that moves less than this per step is resting
HOVER_MM = 1.0  # a hand over the goal that moves less than this per step (median) hovers


def goal_point(state: dict[str, np.ndarray]) -> np.ndarray:
    """Where the object must go (world frame): the centre of the task's goal opening (the hoop's
    rim, or the target box's rim)."""
    return state["goal_opening"][0]


def demo_release_timing(root: Path) -> dict[str, Any]:
    """Median demo length, grasp and release steps, the rest (steps) just before the release, and
    the TCP's offset from the goal at the release (mm, median per axis)."""
    import pyarrow.parquet as pq

    from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

    recording = json.loads((root / "meta" / "ghcbc_recording.json").read_text())
    task = recording["task"]
    env = SawyerEnv(task=task)
    table = pq.read_table(sorted((root / "data").rglob("*.parquet")))
    episodes = np.asarray(table["episode_index"])
    action = np.stack(table["action"].to_numpy(zero_copy_only=False))
    tcp = np.stack(table["observation.ee_pose"].to_numpy(zero_copy_only=False))[:, :3]
    rows, offsets = [], []
    for ep, seed in enumerate(recording["seeds"]):
        a = action[episodes == ep]
        close = int(np.argmax(a[:, GRIP] > 0.5))
        release = close + int(np.argmax(a[close:, GRIP] <= 0.5))
        step_mm = np.linalg.norm(np.diff(a[:, :3], axis=0), axis=1) * 1000
        rest = 0
        while release - rest - 1 >= 0 and step_mm[release - rest - 1] < MOVING_MM:
            rest += 1
        rows.append((len(a), close, release, rest, len(a) - release))
        env.reset(seed=int(seed))
        offsets.append((tcp[episodes == ep][release] - goal_point(env.privileged_state())) * 1000)
    env.close()
    med = np.median(np.array(rows), axis=0)
    keys = ("length", "grasp_step", "release_step", "rest_before_release", "steps_after_release")
    return {
        "n_demos": len(rows),
        **{k: float(v) for k, v in zip(keys, med, strict=True)},
        "tcp_to_goal_mm_at_release": np.round(np.median(offsets, axis=0), 1).tolist(),
    }


def trace_episodes(policy_path: Path, task: str, seed: int, n_episodes: int, device: str) -> list[dict]:
    import torch
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.envs.factory import make_env_pre_post_processors
    from lerobot.policies.factory import make_policy, make_pre_post_processors
    from lerobot.scripts.lerobot_eval import rollout
    from lerobot.utils.import_utils import register_third_party_plugins

    from lerobot_ghcbc.envs.checkpoint_fit import read_checkpoint
    from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig

    register_third_party_plugins()  # GHCBC's config type, as lerobot-eval finds it
    needs = read_checkpoint(policy_path)
    log = Path(tempfile.mkdtemp()) / "outcomes.jsonl"
    env_kwargs: dict[str, Any] = {"task": task, "outcome_log": str(log), "check_checkpoint": False}
    if needs.action_space:
        env_kwargs["action_space"] = needs.action_space
    if needs.image_size:
        env_kwargs["image_height"], env_kwargs["image_width"] = needs.image_size
    env_cfg = SawyerEnvConfig(**env_kwargs)
    policy_cfg = PreTrainedConfig.from_pretrained(policy_path)
    policy_cfg.pretrained_path = str(policy_path)
    policy_cfg.device = device
    policy = make_policy(cfg=policy_cfg, env_cfg=env_cfg).eval()
    pre, post = make_pre_post_processors(
        policy_cfg=policy_cfg,
        pretrained_path=str(policy_path),
        preprocessor_overrides={"device_processor": {"device": device}},
    )
    env_pre, env_post = make_env_pre_post_processors(env_cfg=env_cfg, policy_cfg=policy_cfg)
    vec = env_cfg.create_envs(n_envs=1)[env_cfg.type][0]
    sim = vec.envs[0].unwrapped

    chunks: list[torch.Tensor] = []
    getattr(policy, "inference_model", policy.model).register_forward_hook(
        lambda _m, _i, out: chunks.append(out[0].detach())
    )
    steps: list[dict[str, Any]] = []

    def after_select(p: Any) -> None:
        """Called by rollout after select_action, before env.step: the env still shows the observation."""
        chunk = post(chunks[-1][0]) if chunks else None  # (chunk_size, A), env units
        g_ref = getattr(p, "_gripper_state", None)
        task_state = sim._task
        held_body = "ball" if task == "basketball" else f"block_{task_state.target_block}"
        steps.append(
            {
                "chunk_first": None if chunk is None else float(chunk[0, GRIP]),
                "chunk_min": None if chunk is None else float(chunk[:, GRIP].min()),
                "chunk_open_at": None if chunk is None else open_offset(chunk[:, GRIP].numpy()),
                "g_ref": None if g_ref is None else float(g_ref[0]),
                "held": bool(task_state._hand.holds(sim.data, held_body)),
                "over_goal": bool(task_state.held_over_goal(sim.data)),
                "ee_xyz": sim.ee_pose()[:3].tolist(),
                "goal_xyz": goal_point(sim.privileged_state()).tolist(),
            }
        )
        chunks.clear()

    episodes = []
    for k in range(n_episodes):
        steps.clear()
        out = rollout(
            vec,
            policy,
            env_pre,
            env_post,
            pre,
            post,
            seeds=[seed + k],
            predicted_latents_callback=after_select,
        )
        done = out["done"][0].numpy()
        n = int(np.argmax(done)) + 1 if done.any() else len(done)
        sent = out["action"][0, :n, GRIP].numpy()
        episodes.append(summarise(seed + k, steps[:n], sent))
    vec.close()
    outcomes = {r["seed"]: r["outcome"] for r in map(json.loads, log.read_text().splitlines())}
    for e in episodes:
        e["outcome"] = outcomes.get(e["seed"])
    return episodes


def open_offset(gripper: np.ndarray) -> int | None:
    """First step of a predicted chunk whose gripper command is below the open threshold, or None."""
    below = np.flatnonzero(gripper < DEFAULT_OPEN_THRESHOLD)
    return int(below[0]) if below.size else None


def summarise(seed: int, steps: list[dict], sent: np.ndarray) -> dict[str, Any]:
    """One episode: outcome, when the held object first came over the goal, and what followed."""
    xyz = np.array([s["ee_xyz"] for s in steps])
    to_goal_mm = (xyz - np.array([s["goal_xyz"] for s in steps])) * 1000
    moved_mm = np.r_[np.nan, np.linalg.norm(np.diff(xyz, axis=0), axis=1) * 1000]
    over = [i for i, s in enumerate(steps) if s["over_goal"]]
    first = over[0] if over else None
    after = slice(first, None)
    chunk_min = np.array([np.nan if s["chunk_min"] is None else s["chunk_min"] for s in steps])
    grasp = next((i for i, s in enumerate(steps) if s["held"]), None)
    opened = [] if grasp is None else np.flatnonzero(sent[grasp:] < DEFAULT_OPEN_THRESHOLD) + grasp
    planned = [steps[i]["chunk_open_at"] for i in over if steps[i]["chunk_open_at"] is not None]
    return {
        "seed": seed,
        "outcome": None,  # filled from the env's outcome log
        "steps": len(steps),
        "grasp_step": grasp,
        "first_over_goal_step": first,
        "steps_over_goal": len(over),
        # The first step after the grasp whose sent command would open the hand (toggle rule's threshold).
        "sent_open_step": int(opened[0]) if len(opened) else None,
        # Over the goal: in how many steps the newest chunk plans an opening, and how far ahead (median).
        "steps_over_goal_planning_open": len(planned),
        "median_planned_open_offset": float(np.median(planned)) if planned else None,
        "min_sent_after_over_goal": None if first is None else round(float(sent[after].min()), 3),
        "min_chunk_after_over_goal": None if first is None else round(float(np.nanmin(chunk_min[after])), 3),
        "median_moved_mm_over_goal": None if first is None else round(float(np.nanmedian(moved_mm[over])), 2),
        # The TCP's offset from the goal where the hand opened, or at the end if it never did.
        "tcp_to_goal_mm_at_open": np.round(to_goal_mm[int(opened[0]) if len(opened) else -1], 1).tolist(),
        "sent": np.round(sent, 3).tolist(),
        "chunk_min": np.round(chunk_min, 3).tolist(),
        "chunk_open_at": [s["chunk_open_at"] for s in steps],
        "g_ref": [s["g_ref"] for s in steps],
        "over_goal": [s["over_goal"] for s in steps],
        "moved_mm": np.round(moved_mm, 2).tolist(),
        "tcp_to_goal_mm": np.round(to_goal_mm, 1).tolist(),
    }


def _median(values: list[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return float(np.median(kept)) if kept else None


def aggregate(episodes: list[dict]) -> dict[str, Any]:
    """Over the episodes whose held object reached the goal: how far from its centre the hand opened
    (or ended), and the hovers (median hand motion over the goal under HOVER_MM per step) by outcome."""
    reached = [e for e in episodes if e["first_over_goal_step"] is not None]
    if not reached:
        return {"n_episodes": len(episodes), "n_reached_goal": 0}
    offset = np.array([e["tcp_to_goal_mm_at_open"] for e in reached])
    hovers = [e for e in reached if e["median_moved_mm_over_goal"] < HOVER_MM]
    return {
        "n_episodes": len(episodes),
        "n_reached_goal": len(reached),
        "median_abs_tcp_to_goal_mm_at_open": np.round(np.median(np.abs(offset), axis=0), 1).tolist(),
        "median_xy_distance_mm_at_open": round(float(np.median(np.hypot(offset[:, 0], offset[:, 1]))), 1),
        "n_hovering": len(hovers),
        "hovering_outcomes": dict(Counter(e["outcome"] for e in hovers)),
        "median_planned_open_offset_hovering": _median([e["median_planned_open_offset"] for e in hovers]),
        "median_planned_open_offset_successes": _median(
            [e["median_planned_open_offset"] for e in reached if e["outcome"] == "success"]
        ),
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", type=Path, required=True, help="a checkpoint's pretrained_model folder")
    p.add_argument("--task", default="basketball", help=f"one of {', '.join(TASKS)} (not push_button)")
    p.add_argument("--seed", type=int, default=100000, help="first seed; keep to validation seeds")
    p.add_argument("--episodes", type=int, default=20)
    p.add_argument("--root", type=Path, default=None, help="demos, for their release timing")
    p.add_argument("--device", default="cpu")
    p.add_argument("--output", type=Path, default=None, help="default: results/<task>_gripper_trace.json")
    a = p.parse_args(argv)
    if a.task not in ("basketball", "sort"):
        raise SystemExit(f"--task {a.task!r}: only basketball and sort carry an object; use one of them.")
    if not (a.policy / "config.json").is_file():
        raise SystemExit(f"--policy {a.policy}: no config.json; pass a checkpoint's pretrained_model folder.")
    if a.seed >= 200000:
        raise SystemExit(f"--seed {a.seed}: the test seeds start at 200000; trace validation seeds below it.")
    if a.episodes < 1:
        raise SystemExit(f"--episodes {a.episodes}: must be at least 1.")
    episodes = trace_episodes(a.policy, a.task, a.seed, a.episodes, a.device)
    result: dict[str, Any] = {
        "policy": str(a.policy),
        "task": a.task,
        "seed": a.seed,
        "summary": aggregate(episodes),
        "episodes": episodes,
    }
    if a.root is not None:
        result["demos"] = demo_release_timing(a.root)
    out = a.output or Path("results") / f"{a.task}_gripper_trace.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(result) + "\n")
    tmp.replace(out)
    print(
        "seed    outcome      steps grasp over@ n_over opens@ planning plan_ahead min_sent moved_mm tcp-goal@open"
    )
    for e in episodes:
        print(
            f"{e['seed']} {e['outcome']!s:12s} {e['steps']:5d} {e['grasp_step']!s:>5} "
            f"{e['first_over_goal_step']!s:>5} {e['steps_over_goal']:6d} {e['sent_open_step']!s:>6} "
            f"{e['steps_over_goal_planning_open']:8d} {e['median_planned_open_offset']!s:>10} "
            f"{e['min_sent_after_over_goal']!s:>8} {e['median_moved_mm_over_goal']!s:>8} "
            f"{e['tcp_to_goal_mm_at_open']}"
        )
    print("summary:", result["summary"])
    if "demos" in result:
        print("demos (median):", result["demos"])
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
