"""Stages `evaluate` (every checkpoint on the validation seeds), `test` (the checkpoint chosen on
validation and the final one, on the test seeds; GHCBC also with z = 0) and `blind-floor`."""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from pathlib import Path

from experiments.reproduce.common import (
    LATENT_PRIOR_POLICIES,
    TEST_SEED,
    VAL_SEED,
    Args,
    bin_,
    checkpoints,
    dataset_root,
    last_step,
    recorded_cameras,
    recorded_episode_length,
    run,
    run_dir_of,
    runs,
    space_of,
    target_steps,
)
from experiments.reproduce.results import EvalPoint, read_eval_info, select_best
from experiments.reproduce.stats import confirm_candidates, select_confirmed


def eval_command(
    a: Args, task: str, pol: str, model: Path, out: Path, seed: int, n_episodes: int, extra: list[str]
) -> list[str]:
    return [
        bin_("lerobot-eval"),
        f"--policy.path={model}",
        "--env.type=ghcbc_sawyer",
        f"--env.task={task}",
        f"--env.action_space={space_of(pol)}",
        f"--eval.n_episodes={n_episodes}",
        f"--eval.batch_size={min(a.eval_batch_size, n_episodes)}",
        f"--seed={seed}",
        f"--output_dir={out}",
        f"--policy.device={a.device}",
        *([f"--env.episode_length={n}"] if (n := recorded_episode_length(a, task)) is not None else []),
        *([f"--env.cameras={c}"] if (c := recorded_cameras(a, task)) not in (None, "wrist") else []),
        *extra,
    ]


def attach_failures(eval_dir: Path) -> None:
    """Store the episodes' failure categories in eval_info.json, so its copy in results/ has them."""
    try:
        from lerobot_ghcbc.evaluation.failures import attach_outcomes
    except ImportError:
        return
    try:
        attach_outcomes(eval_dir)
    except (FileNotFoundError, KeyError, ValueError) as e:
        print(f"[eval] no failure categories for {eval_dir.name}: {e}")


def evaluate_into(
    a: Args,
    task: str,
    pol: str,
    model: Path,
    out: Path,
    seed: int,
    n_episodes: int,
    extra: Sequence[str] = (),
) -> None:
    """One lerobot-eval run into `out`, via `out.partial`: only complete evaluations count."""
    if (out / "eval_info.json").exists():
        return
    tmp = out.with_name(out.name + ".partial")
    if tmp.exists() and not a.dry_run:
        shutil.rmtree(tmp)
    cmd = eval_command(a, task, pol, model, tmp, seed, n_episodes, list(extra))
    threads = max(1, (os.cpu_count() or 1) // a.eval_jobs) if a.eval_jobs > 1 else None
    run(cmd, a.dry_run, log=out.parent / f"{out.name}.log", threads=threads)
    if not a.dry_run:
        attach_failures(tmp)
        tmp.rename(out)


def run_jobs(a: Args, jobs: list[Callable[[], None]]) -> None:
    """Run `jobs` (evaluations) `a.eval_jobs` at a time, in order; the first failure is raised once
    the others have finished, so no completed evaluation is lost."""
    if a.eval_jobs <= 1 or a.dry_run or len(jobs) <= 1:
        for job in jobs:
            job()
        return
    with ThreadPoolExecutor(max_workers=a.eval_jobs) as pool:
        futures = [pool.submit(job) for job in jobs]
    for future in futures:
        future.result()


def evaluations(eval_root: Path, seed: int) -> dict[int, EvalPoint]:
    """{step: evaluation} of the complete evaluations under `eval_root` (<step>/eval_info.json)."""
    return {
        int(p.parent.name): read_eval_info(p, int(p.parent.name), seed)
        for p in sorted(eval_root.glob("*/eval_info.json"))
        if p.parent.name.isdigit()  # not the .partial of an interrupted one
    }


def stage_evaluate(a: Args) -> None:
    """Every checkpoint on `--val-episodes` validation episodes; then, once training is finished,
    the top CONFIRM_TOP of them again on `--confirm-episodes` (the selection's larger sample)."""
    validate = []
    for task, pol, seed in runs(a):
        run_dir = run_dir_of(a, task, pol, seed)
        for step, model in checkpoints(run_dir):
            if a.eval_steps is None or step in a.eval_steps:
                out = run_dir / "eval" / f"{step:06d}"
                validate.append(partial(evaluate_into, a, task, pol, model, out, VAL_SEED, a.val_episodes))
    run_jobs(a, validate)
    confirm = []
    for task, pol, seed in runs(a):
        run_dir = run_dir_of(a, task, pol, seed)
        ckpts = dict(checkpoints(run_dir))
        done, target = last_step(run_dir), target_steps(run_dir)
        if a.confirm_episodes <= 0 or done is None or target is None or done < target:
            continue  # confirm only on the finished curve: the top 3 of a partial one may change
        val = [p for s, p in evaluations(run_dir / "eval", VAL_SEED).items() if s in ckpts]
        for step in confirm_candidates(val):
            out = run_dir / "eval_confirm" / f"{step:06d}"
            confirm.append(
                partial(evaluate_into, a, task, pol, ckpts[step], out, VAL_SEED, a.confirm_episodes)
            )
    run_jobs(a, confirm)


def reported_steps(run_dir: Path, confirm_episodes: int = 0) -> tuple[int, int] | None:
    """(chosen step, final step) of a run, or None (no checkpoints, no validation, or its
    confirmations still to run). Chosen: the best of the confirmed top checkpoints on their larger
    evaluation when `confirm_episodes` > 0, else the best by the first validation."""
    ckpts = dict(checkpoints(run_dir))
    val = evaluations(run_dir / "eval", VAL_SEED)
    validated = [p for s, p in val.items() if s in ckpts]
    if not validated:
        return None
    if missing := sorted(set(ckpts) - set(val)):
        print(f"[test] {run_dir}: checkpoints {missing} have no validation yet; best is over {sorted(val)}")
    if confirm_episodes <= 0:
        return select_best(validated).step, max(ckpts)
    confirmed = evaluations(run_dir / "eval_confirm", VAL_SEED)
    if missing := sorted(set(confirm_candidates(validated)) - set(confirmed)):
        print(f"[test] {run_dir}: checkpoints {missing} are not confirmed on {confirm_episodes} episodes yet")
        return None
    return select_confirmed(validated, confirmed).step, max(ckpts)


def stage_test(a: Args) -> None:
    headline: list[Callable[[], None]] = []
    prior_tests: list[Callable[[], None]] = []
    for task, pol, seed in runs(a):
        run_dir = run_dir_of(a, task, pol, seed)
        done, target = last_step(run_dir), target_steps(run_dir)
        if not a.test_unfinished and (done is None or target is None or done < target):
            state = "not trained yet" if done is None else f"training not finished (step {done} of {target})"
            print(f"[test] {run_dir}: {state}, skipping (--test-unfinished tests it anyway)")
            continue
        targets = reported_steps(run_dir, a.confirm_episodes)
        if targets is None:
            print(f"[test] {run_dir}: no validated checkpoint yet (run evaluate first), skipping")
            continue
        ckpts = dict(checkpoints(run_dir))
        steps = sorted(set(targets))
        # The headline tests first, the z = 0 diagnostics after: a session that ends mid-stage
        # then loses a diagnostic, not a reported number.
        for step in steps:
            out = run_dir / "test" / f"{step:06d}"
            headline.append(
                partial(evaluate_into, a, task, pol, ckpts[step], out, TEST_SEED, a.test_episodes)
            )
        if not a.prior_test or pol not in LATENT_PRIOR_POLICIES:
            continue
        for step in steps:
            out = run_dir / "test_prior" / f"{step:06d}"
            prior = ["--policy.latent_prior_at_inference=true"]
            prior_tests.append(
                partial(evaluate_into, a, task, pol, ckpts[step], out, TEST_SEED, a.test_episodes, prior)
            )
    run_jobs(a, headline + prior_tests)


def blind_floor_available() -> bool:
    try:
        return importlib.util.find_spec("lerobot_ghcbc.evaluation.blind_floor") is not None
    except ModuleNotFoundError:
        return False


def stage_blind_floor(a: Args) -> None:
    """Per task, the demos' mean EE trajectory replayed open loop on the test seeds."""
    if not blind_floor_available():
        print("[blind-floor] lerobot_ghcbc.evaluation.blind_floor is not installed, skipping")
        return
    out = a.results_dir / "blind_floor.json"
    have = json.loads(out.read_text()) if out.exists() else {}
    for task in a.tasks:
        if (r := have.get(task)) and r.get("seed") == TEST_SEED and r.get("n_episodes") == a.test_episodes:
            print(f"[blind-floor] {task} in {out}, skipping")
            continue
        root = dataset_root(a, task, "ee_pose")
        if not (root / "meta" / "info.json").exists() and not a.dry_run:
            print(f"[blind-floor] {root} not recorded yet, skipping {task}")
            continue
        exe = bin_("lerobot-ghcbc-blind-floor")
        prog = [exe] if Path(exe).exists() else [sys.executable, "-m", "lerobot_ghcbc.evaluation.blind_floor"]
        cmd = [
            *prog,
            f"--root={root}",
            f"--task={task}",
            f"--n-episodes={a.test_episodes}",
            f"--seed={TEST_SEED}",
            f"--output={out}",
            *([f"--episode-length={n}"] if (n := recorded_episode_length(a, task)) is not None else []),
        ]
        if not a.dry_run:
            out.parent.mkdir(parents=True, exist_ok=True)
        run(cmd, a.dry_run, log=a.runs_dir / "blind_floor" / f"{task}.log")
