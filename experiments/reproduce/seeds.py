"""summary.json's fields across training seeds: `per_seed`, `pooled_test`, and in GHCBC's entry its
`history_effect` and its `comparison` with the stronger baseline, counted over seeds.

The default seed's run is the entry collect already wrote (its curve, selection and tests); other
seeds' runs (`<policy>_seed<S>`) add a record each, with their eval files copied into results/ so
every number stays checkable. An entry carried over from an earlier collect (its run is gone)
keeps its own test files, which are enough to rebuild its seed record.
"""

from __future__ import annotations

import json
import shlex
from collections.abc import Callable
from pathlib import Path
from typing import Any

from experiments.reproduce.common import (
    DEFAULT_TRAIN_SEED,
    REPO,
    TEST_SEED,
    Args,
    launch_record,
    rel,
    train_log,
)
from experiments.reproduce.evaluate import evaluations, reported_steps
from experiments.reproduce.results import BASELINES, EvalPoint, read_eval_info, train_hours
from experiments.reproduce.stats import Paired, mcnemar_exact, p_stored, paired, pooled, seed_difference

SEED_DIRS = ("eval", "eval_confirm", "test", "test_prior")  # where a seed's eval files are committed


def other_seed_runs(a: Args, task: str, pol: str) -> list[tuple[int, Path]]:
    """(seed, run dir) of the runs of `pol` on `task` with a training seed other than the default."""
    root = a.runs_dir / task
    found = []
    for path in sorted(root.glob(f"{pol}_seed*")) if root.exists() else []:
        tail = path.name.removeprefix(f"{pol}_seed")
        if path.is_dir() and tail.isdigit():
            found.append((int(tail), path))
    return found


def first_stage(run_dir: Path) -> dict[str, Any] | None:
    """A second stage's first (the driver's --init-from, LeRobot's --policy.path in the command that
    launched it): the checkpoint it started from, its step, and that run's training hours up to it,
    None where that run's log is gone. None for a run trained from scratch."""
    record = launch_record(run_dir)
    if not record.exists():
        return None
    command = json.loads(record.read_text()).get("command") or ""
    start = next(
        (arg.split("=", 1)[1] for arg in shlex.split(command) if arg.startswith("--policy.path=")), None
    )
    if start is None:
        return None
    ckpt = Path(start) if Path(start).is_absolute() else REPO / start
    if ckpt.parent.name.isdigit():  # <run>/checkpoints/<step>/pretrained_model
        step, run = int(ckpt.parent.name), ckpt.parents[2]
    else:  # a checkpoint outside a run tree (e.g. from the Hub): its training time is not ours to know
        step, run = None, None
    hours = train_hours([train_log(run)])[1].get(step) if run is not None else None
    return {"checkpoint": rel(ckpt), "step": step, "train_hours": hours}


def _result(point: EvalPoint | None) -> dict[str, Any] | None:
    if point is None:
        return None
    return {
        "pc_success": round(point.pc_success, 1),
        "n_episodes": point.n_episodes,
        "eval_info": str(point.eval_info),
    }


def _record(
    seed: int,
    step: int | None,
    test: EvalPoint | None,
    prior: EvalPoint | None,
    hours: float | None,
    final: EvalPoint | None = None,
):
    return {
        "seed": seed,
        "selected_step": step,
        "test": _result(test),
        "test_zero_z": _result(prior),
        "final_step": None if final is None else final.step,
        "test_final": _result(final),  # the last checkpoint's test: what a run without selection reports
        "train_hours": hours,
    }  # fmt: skip


def _point(record: dict[str, Any] | None) -> EvalPoint | None:
    if not record or not record.get("eval_info"):
        return None
    path = Path(record["eval_info"])
    return read_eval_info(path if path.is_absolute() else REPO / path, record.get("step") or 0, TEST_SEED)


def default_seed_record(entry: dict[str, Any]) -> dict[str, Any]:
    """The default seed's record, from the entry collect wrote (or carried over)."""
    step = (entry.get("selection") or {}).get("best_step")
    test = _point((entry.get("test") or {}).get("best"))
    prior = _point((entry.get("test_latent_prior") or {}).get("best"))
    final = _point((entry.get("test") or {}).get("final"))
    record = _record(DEFAULT_TRAIN_SEED, step, test, prior, entry.get("train_hours"), final)
    return {**record, **({"first_stage": entry["first_stage"]} if entry.get("first_stage") else {})}


def seed_record(a: Args, seed: int, run_dir: Path, copies: list[tuple[Path, Path]], name: str, task: str):
    """One other seed's record from its run on disk; adds its eval files to `copies`."""
    step, final_step = reported_steps(run_dir, a.confirm_episodes) or (None, None)
    found: dict[str, EvalPoint | None] = {}
    for sub in ("test", "test_prior"):  # every tested checkpoint's file lands in results/
        for point in evaluations(run_dir / sub, TEST_SEED).values():
            dst = a.results_dir / sub / task / name / f"{point.step:06d}.json"
            copies.append((point.eval_info, dst))
            copied = EvalPoint(point.step, point.n_episodes, point.n_success, Path(rel(dst)), point.seed)
            for which, at in (("selected", step), ("final", final_step)):
                if point.step == at:
                    found[f"{sub}_{which}"] = copied
    curve = []  # the validation curve the step was chosen on, as the default seed's entry has it
    for sub in ("eval", "eval_confirm"):
        for point in evaluations(run_dir / sub, 100_000).values():
            copies.append((point.eval_info, a.results_dir / sub / task / name / f"{point.step:06d}.json"))
            if sub == "eval":
                curve.append(
                    {
                        "step": point.step,
                        "pc_success": round(point.pc_success, 1),
                        "n_episodes": point.n_episodes,
                    }
                )
    hours = train_hours([train_log(run_dir)])[0]
    record = _record(
        seed,
        step,
        found.get("test_selected"),
        found.get("test_prior_selected"),
        hours,
        found.get("test_final"),
    )
    start = first_stage(run_dir)
    return {
        **record,
        **({"first_stage": start} if start else {}),
        "curve": sorted(curve, key=lambda c: c["step"]),
    }


def history_effect(records: list[dict[str, Any]]) -> dict[str, Any] | None:
    """Encoder z against z = 0 on the same test seeds, every training seed's episodes together; each
    record with both tests also gets its own seed's paired test (`history_effect`), in place."""
    pairs = []
    for r in records:
        if r["test"] and r["test_zero_z"]:
            pairs.append(
                paired(REPO / r["test"]["eval_info"], REPO / r["test_zero_z"]["eval_info"], TEST_SEED)
            )
            r["history_effect"] = _effect(pairs[-1:])
    return _effect(pairs) if pairs else None


def _effect(pairs: list[Paired]) -> dict[str, Any]:
    n = sum(p.n_episodes for p in pairs)
    only_a, only_b = sum(p.only_a for p in pairs), sum(p.only_b for p in pairs)
    return {
        "pc_encoder_z": round(sum(p.pc_a * p.n_episodes for p in pairs) / n, 1),
        "pc_zero_z": round(sum(p.pc_b * p.n_episodes for p in pairs) / n, 1),
        "n_episodes": n,
        "n_seeds": len(pairs),
        "discordant": [only_a, only_b],
        "p_value": p_stored(mcnemar_exact(only_a, only_b)),
        "test": "exact McNemar (two-sided) on seed-paired test episodes, training seeds pooled",
    }


def tested_points(records: list[dict[str, Any]]) -> list[EvalPoint]:
    """The tested chosen checkpoints of `per_seed` records, as points to pool."""
    return [_point({**r["test"], "step": r["selected_step"]}) for r in records if r["test"]]


def attach_seeds(
    a: Args,
    summary: dict[str, dict[str, Any]],
    copy: Callable[[Path, Path], None],
    previous: dict[str, dict[str, Any]] | None = None,
) -> list[tuple[Path, Path]]:
    """Add per_seed, pooled_test and, to GHCBC's entries, history_effect and comparison, in place;
    copies the other seeds' eval files into results/ with `copy` and returns them. A seed whose run
    is gone keeps its record from `previous` (the summary collect read), and its committed files."""
    copies: list[tuple[Path, Path]] = []
    for task, entries in summary.items():
        for pol, entry in entries.items():
            records = [default_seed_record(entry)]
            found = other_seed_runs(a, task, pol)
            for seed, run_dir in found:
                new: list[tuple[Path, Path]] = []
                records.append(seed_record(a, seed, run_dir, new, run_dir.name, task))
                for src, dst in new:
                    copy(src, dst)
                copies += new
            before = (previous or {}).get(task, {}).get(pol) or {}
            gone = [r for r in before.get("per_seed", [])[1:] if r["seed"] not in {s for s, _ in found}]
            for old in gone:
                if kept := carried_seed(a, task, pol, old, before, entry):
                    records.append({**old, "carried_over": True})
                    copies += kept
            known = {r["seed"]: r.get("first_stage") for r in before.get("per_seed", [])}
            for r in records:
                keep_known_cost(r.get("first_stage"), known.get(r["seed"]))
            keep_known_cost(entry.get("first_stage"), before.get("first_stage"))
            entry["per_seed"] = records[:1] + sorted(records[1:], key=lambda r: r["seed"])
            tested = tested_points(records)
            entry["pooled_test"] = {**pooled(tested), "n_seeds": len(tested)} if tested else None
            if pol == "ghcbc":
                entry["history_effect"] = history_effect(records)
        if "ghcbc" in entries:
            entries["ghcbc"]["comparison"] = compare(entries)
    return copies


def keep_known_cost(start: dict[str, Any] | None, before: dict[str, Any] | None) -> None:
    """A first stage's hours are read from its run's log; once that run is gone (another session's
    outputs/), keep the hours an earlier collect read for the same checkpoint, in place."""
    if start and start["train_hours"] is None and before and before["checkpoint"] == start["checkpoint"]:
        start["train_hours"] = before.get("train_hours")


def carried_seed(
    a: Args, task: str, pol: str, old: dict[str, Any], before: dict[str, Any], entry: dict[str, Any]
) -> list[tuple[Path, Path]]:
    """The committed eval files of a training seed whose run is gone, to keep its record `old`; none
    (and a line saying why) when it is forgotten, its files are missing, or the default seed's run
    was trained anew another way, so that the record would pool two different trainings."""
    why = f"[collect] {task}/{pol}: training seed {old['seed']}'s run is gone;"
    if f"{task}/{pol}/{old['seed']}" in a.forget:
        print(f"{why} dropping its record (--forget)")
        return []
    if before.get("command") != entry.get("command"):
        print(
            f"{why} dropping its record: seed {DEFAULT_TRAIN_SEED}'s training command changed since it "
            "was pooled with it (retrain it, or collect into another --results-dir)"
        )
        return []
    tests = [old[k]["eval_info"] for k in ("test", "test_zero_z") if old.get(k)]
    if missing := [f for f in tests if not (REPO / f).exists()]:
        print(f"{why} dropping its record: its committed test files are missing: {missing}")
        return []
    print(f"{why} keeping its record")
    kept = (a.results_dir / sub / task / f"{pol}_seed{old['seed']}" for sub in SEED_DIRS)
    return [(f, f) for d in kept if d.is_dir() for f in sorted(d.glob("*.json"))]


def compare(entries: dict[str, Any]) -> dict[str, Any] | None:
    """GHCBC against the baseline with the higher pooled test success, seed by seed: each training
    seed tested for both, paired by seed number."""
    ghcbc = entries.get("ghcbc")
    baselines = {b: entries[b] for b in BASELINES if b in entries and entries[b].get("pooled_test")}
    if not ghcbc or not ghcbc.get("pooled_test") or not baselines:
        return None
    stronger = max(baselines, key=lambda b: baselines[b]["pooled_test"]["pc_success"])
    mine = {r["seed"]: r["test"]["pc_success"] for r in ghcbc["per_seed"] if r["test"]}
    theirs = {r["seed"]: r["test"]["pc_success"] for r in baselines[stronger]["per_seed"] if r["test"]}
    both = sorted(set(mine) & set(theirs))
    return {
        "stronger_baseline": stronger,
        "pooled_difference": round(ghcbc["pooled_test"]["pc_success"] - baselines[stronger]["pooled_test"]["pc_success"], 1),
        "per_seed_difference": seed_difference([mine[s] - theirs[s] for s in both]) if both else None,
    }  # fmt: skip
