"""Could GHCBC's history tell anything about the demos' next actions that the current step does not?

    MUJOCO_GL=egl python -m experiments.diagnostics.history_information --root data/basketball_ee_pose

The HC latent only helps if the history window (the up to k past steps since the last gripper
toggle, paper Sec. III) predicts the action chunk a_{t:t+H} better than what the decoder already
has: the current frame, the state and the GC tokens (p_t, a_ref, p_ref). This measures that on
the demos themselves, with the best case for the current step: the objects' true poses stand in
for what the wrist image shows. The demos of --root are rolled out again from their seeds (the
rolled actions must match the recorded ones) and one small MLP per input set is fit
to the normalised chunk, with episodes held out (K folds). Only the action part of the history is
modelled: GHCBC's encoder also sees the past frames' features, which show where the objects were
(here the objects' poses now stand in for the current frame only). Input sets:

- ``current``: EE pose and joints (with the gripper), the reference pose, the objects' poses now;
- ``current+history``: the same plus the policy's history window (k past actions, masked by the
  segment rule of :mod:`lerobot_ghcbc.policy.history`, and its number of valid steps);
- ``current+last_action``: ``current`` plus the history's newest slot alone, a_{t-1} (zero right
  after a toggle): how much of the history's gain is the previous command, the channel of the
  copycat problem (Wen et al. 2020);
- ``current+history_length``: ``current`` plus the window's number of valid slots alone, the steps
  since the last toggle capped at k: how much of the gain is a clock of the segment;
- ``current+clock``: the same as ``current`` plus the expert's own clock t and the scene at reset.
  The experts are open-loop plans of the scene at reset, a_t = plan(scene_0)[t], so this set
  determines the chunk (an ideal regressor's error would be 0); what the MLP leaves with it is the
  cost of learning the plans from the other folds' demos. The sets therefore compare how well a regressor of this
  size learns the chunk from each, information and ease of learning together;
- ``no_objects``: ``current`` without the objects' poses, a check that the measurement has power
  (the objects matter).

The error is the mean L1 over the chunk's elements in the policy's normalised action units (mean /
std of the demos), the unit of GHCBC's reconstruction loss, averaged over the held-out frames. The
difference to ``current`` is paired (the same frames) with a 95 % interval from resampling
held-out episodes. One MLP fit per set and fold (``--seed`` sets the folds and the fits; another
seed is the check on the fits' own randomness). Writes --output (JSON).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow.parquet as pq
import torch

from experiments.diagnostics import require_recording
from lerobot_ghcbc.constants import REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE
from lerobot_ghcbc.datasets.features import annotate_episode
from lerobot_ghcbc.envs.sawyer_env import SawyerEnv
from lerobot_ghcbc.experts import make_expert
from lerobot_ghcbc.experts.rollout import rollout
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.history import history_valid_mask

CHUNK = GHCBCConfig.chunk_size  # H, the policy's default
HISTORY = GHCBCConfig.history_length  # k, the policy's default
# Privileged fields left out: constant sizes, and the goal's opening (it follows from the goal's pose).
CONSTANT_KEYS = ("radius", "size", "opening", "height")
INPUT_SETS = (
    "current",
    "current+history",
    "current+last_action",
    "current+history_length",
    "current+clock",
    "no_objects",
)
MATCH_TOLERANCE = 1e-4  # rolled-out against recorded actions


def _objects(state: dict[str, np.ndarray]) -> np.ndarray:
    return np.concatenate(
        [np.ravel(v) for k, v in sorted(state.items()) if not any(c in k for c in CONSTANT_KEYS)]
    )


def roll_demos(root: Path) -> tuple[str, list[dict[str, np.ndarray]]]:
    """The demos of ``root`` rolled out again from their seeds, with the objects' poses per step."""
    recording = json.loads((root / "meta" / "ghcbc_recording.json").read_text())
    if recording["action_space"] != "ee_pose":
        raise SystemExit(
            f"--root {root}: recorded in {recording['action_space']!r}; use the ee_pose dataset."
        )
    task = recording["task"]
    table = pq.read_table(sorted((root / "data").rglob("*.parquet")), columns=["episode_index", "action"])
    recorded_episodes = np.asarray(table["episode_index"])
    recorded_actions = np.stack(table["action"].to_numpy(zero_copy_only=False))
    env = SawyerEnv(task=task, action_space="ee_pose", max_episode_steps=recording.get("episode_length"))
    expert = make_expert(task, **recording.get("expert_options", {}))
    demos = []
    for ep, seed in enumerate(recording["seeds"]):
        actions, ee_pose, state, after = [], [], [], []
        for step in rollout(env, expert, int(seed)):
            actions.append(step.action)
            ee_pose.append(step.obs["ee_pose"])
            state.append(step.obs["agent_pos"])
            after.append(_objects(env.privileged_state()))  # the objects at the next observation
        actions = np.stack(actions)
        recorded = recorded_actions[recorded_episodes == ep]
        if actions.shape != recorded.shape or np.abs(actions - recorded).max() > MATCH_TOLERANCE:
            raise SystemExit(
                f"--root {root}: episode {ep} (seed {seed}) rolls out differently from its recording; "
                "the demos come from other experts or another world: record them again."
            )
        env.reset(seed=int(seed))  # deterministic: the scene the rollout started from
        scene_0 = _objects(env.privileged_state())
        ee_pose, state = np.stack(ee_pose), np.stack(state)
        demos.append(
            {
                "actions": actions,
                "ee_pose": ee_pose,
                "state": state,
                "objects": np.stack([scene_0, *after[:-1]]),
                "scene_0": np.repeat(scene_0[None], len(actions), axis=0),
                **annotate_episode(actions, state, ee_pose),
            }
        )
    env.close()
    return task, demos


def history_window(actions: np.ndarray, steps_since_toggle: np.ndarray, k: int = HISTORY) -> np.ndarray:
    """(T, k * A + 1): the policy's history window of every step (past actions, zero where masked)
    and its number of valid slots, by the rule the policy trains and acts with."""
    t_len, a_dim = actions.shape
    t = np.arange(t_len)[:, None]
    source = t - np.arange(k, 0, -1)[None]  # slot i holds step t - (k - i)
    valid = history_valid_mask(
        torch.as_tensor(steps_since_toggle.reshape(-1)), torch.as_tensor(source < 0), k
    ).numpy()
    window = np.where(valid[..., None], actions[np.clip(source, 0, None)], 0.0)
    return np.c_[window.reshape(t_len, k * a_dim), valid.sum(1)]


def inputs(demo: dict[str, np.ndarray], which: str) -> np.ndarray:
    """(T, D) the input set ``which`` (see the module docstring) of one demo."""
    parts = [demo["ee_pose"], demo["state"], demo[REFERENCE_STATE], demo[REFERENCE_EE_POSE]]
    if which != "no_objects":
        parts.append(demo["objects"])
    if which == "current+history":
        parts.append(history_window(demo["actions"], demo[STEPS_SINCE_TOGGLE]))
    if which == "current+last_action":  # the newest history slot alone: the copycat channel
        parts.append(history_window(demo["actions"], demo[STEPS_SINCE_TOGGLE], k=1))
    if which == "current+history_length":  # the window's number of valid slots: a clock capped at k
        parts.append(history_window(demo["actions"], demo[STEPS_SINCE_TOGGLE])[:, -1:])
    if which == "current+clock":
        parts += [np.arange(len(demo["actions"]))[:, None], demo["scene_0"]]
    return np.concatenate(parts, axis=1).astype(np.float32)


def chunks(actions: np.ndarray, horizon: int = CHUNK) -> tuple[np.ndarray, np.ndarray]:
    """(T, H, A) the chunk a_{t:t+H} of every step and (T, H) whether each element is a real step."""
    source = np.arange(len(actions))[:, None] + np.arange(horizon)[None]
    real = source < len(actions)
    return actions[np.minimum(source, len(actions) - 1)], real


def fit_and_score(
    x_train: np.ndarray,
    y_train: np.ndarray,
    m_train: np.ndarray,
    x_test: np.ndarray,
    y_test: np.ndarray,
    m_test: np.ndarray,
    steps: int,
    seed: int,
) -> tuple[np.ndarray, float]:
    """Per held-out frame, the masked mean L1 of an MLP fit on the training frames; and its
    training error (to see overfitting)."""
    torch.manual_seed(seed)
    mean, std = x_train.mean(0), x_train.std(0)
    std[std < 1e-6] = 1.0
    xt, xe = (torch.as_tensor((x - mean) / std) for x in (x_train, x_test))
    yt, mt = torch.as_tensor(y_train.reshape(len(y_train), -1)), torch.as_tensor(m_train)
    net = torch.nn.Sequential(
        torch.nn.Linear(xt.shape[1], 256),
        torch.nn.ReLU(),
        torch.nn.Linear(256, 256),
        torch.nn.ReLU(),
        torch.nn.Linear(256, yt.shape[1]),
    )
    opt = torch.optim.AdamW(net.parameters(), lr=1e-3, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, steps)
    a_dim = y_train.shape[-1]

    def errors(x: torch.Tensor, y: torch.Tensor, m: torch.Tensor) -> torch.Tensor:
        diff = (net(x) - y).abs().reshape(len(x), -1, a_dim).mean(-1)  # (N, H)
        return (diff * m).sum(1) / m.sum(1)

    gen = torch.Generator().manual_seed(seed)
    for _ in range(steps):
        idx = torch.randint(len(xt), (256,), generator=gen)
        loss = errors(xt[idx], yt[idx], mt[idx]).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
    with torch.no_grad():
        train_error = float(errors(xt, yt, mt).mean())
        test = errors(xe, torch.as_tensor(y_test.reshape(len(y_test), -1)), torch.as_tensor(m_test))
    return test.numpy(), train_error


def analyse(root: Path, folds: int, steps: int, seed: int, n_boot: int = 2000) -> dict[str, Any]:
    task, demos = roll_demos(root)
    all_actions = np.concatenate([d["actions"] for d in demos])
    a_mean, a_std = all_actions.mean(0), np.maximum(all_actions.std(0), 1e-6)
    targets = [chunks((d["actions"] - a_mean) / a_std) for d in demos]
    episode_of = np.concatenate([np.full(len(d["actions"]), i) for i, d in enumerate(demos)])
    fold_of = np.random.default_rng(seed).permutation(len(demos)) % folds
    errors: dict[str, np.ndarray] = {}
    train_errors: dict[str, list[float]] = {}
    for which in INPUT_SETS:
        x = [inputs(d, which) for d in demos]
        errors[which] = np.zeros(len(episode_of))
        train_errors[which] = []
        for f in range(folds):
            train = [i for i in range(len(demos)) if fold_of[i] != f]
            test = [i for i in range(len(demos)) if fold_of[i] == f]

            def stack(ids: list[int], part: int, xs: list[np.ndarray] = x) -> np.ndarray:
                return np.concatenate([xs[i] if part < 0 else targets[i][part] for i in ids]).astype(
                    np.float32
                )

            err, train_err = fit_and_score(
                stack(train, -1), stack(train, 0), stack(train, 1),
                stack(test, -1), stack(test, 0), stack(test, 1),
                steps, seed + f,
            )  # fmt: skip
            errors[which][np.isin(episode_of, test)] = err
            train_errors[which].append(train_err)
    rng = np.random.default_rng(seed)
    boots = rng.integers(len(demos), size=(n_boot, len(demos)))

    frames = np.bincount(episode_of, minlength=len(demos))
    rows = {}
    for which in INPUT_SETS:
        # per-episode sums of the paired frame differences: resampling episodes keeps frames together
        diff = np.bincount(episode_of, weights=errors[which] - errors["current"], minlength=len(demos))
        resampled = diff[boots].sum(1) / frames[boots].sum(1)
        rows[which] = {
            "l1": float(errors[which].mean()),
            "l1_train": float(np.mean(train_errors[which])),
            "minus_current": float(diff.sum() / frames.sum()),
            "minus_current_ci95": [
                float(np.quantile(resampled, 0.025)),
                float(np.quantile(resampled, 0.975)),
            ],
        }
    return {
        "root": str(root),
        "task": task,
        "n_episodes": len(demos),
        "n_frames": len(episode_of),
        "chunk": CHUNK,
        "history_length": HISTORY,
        "folds": folds,
        "mlp_steps": steps,
        "seed": seed,
        "unit": "mean L1 over the chunk's real elements, actions normalised by the demos' mean / std",
        "input_sets": rows,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--root", type=Path, default=Path("data/basketball_ee_pose"))
    parser.add_argument("--folds", type=int, default=5, help="episode folds (each held out once)")
    parser.add_argument("--steps", type=int, default=3000, help="MLP optimiser steps per fold")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--output", type=Path, default=None, help="default: results/history/history_information_<task>.json"
    )
    args = parser.parse_args()
    require_recording(args.root)
    if args.folds < 2:
        raise SystemExit(f"--folds {args.folds}: need at least 2 (each fold is held out once).")
    if args.steps < 1:
        raise SystemExit(f"--steps {args.steps}: must be >= 1.")
    torch.set_num_threads(1)
    result = analyse(args.root, args.folds, args.steps, args.seed)
    output = args.output or Path("results/history") / f"history_information_{result['task']}.json"
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_suffix(".tmp")
    tmp.write_text(json.dumps(result, indent=2) + "\n")
    tmp.replace(output)
    print(f"{result['n_episodes']} demos ({result['n_frames']} frames) of {args.root}, {args.folds} folds:")
    for which, row in result["input_sets"].items():
        lo, hi = row["minus_current_ci95"]
        print(
            f"  {which:16s} held-out L1 {row['l1']:.4f} (train {row['l1_train']:.4f}), "
            f"minus current {row['minus_current']:+.4f} [{lo:+.4f}, {hi:+.4f}]"
        )
    print(f"wrote {output}")


if __name__ == "__main__":
    main()
