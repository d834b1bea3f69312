"""Stage `collect`: results/summary.json, table.md and plots from every evaluation on disk, with a
copy of each eval_info.json (and one video per reported checkpoint) in results/."""

from __future__ import annotations

import dataclasses
import datetime as dt
import json
import os
import shutil
from pathlib import Path
from typing import Any

from experiments.reproduce.common import (
    LATENT_PRIOR_POLICIES,
    POLICIES,
    REPO,
    TASKS,
    TEST_SEED,
    VAL_SEED,
    Args,
    checkpoints,
    dataset_root,
    last_step,
    launch_record,
    pairs,
    portable,
    rel,
    run_dir_of,
    space_of,
    train_log,
)
from experiments.reproduce.evaluate import evaluations
from experiments.reproduce.results import (
    markdown_table,
    plot_curves,
    plot_headline,
    repo_relative,
    repo_relative_text,
    summarise,
    train_hours,
    wilson_interval,
    write_atomic,
)
from experiments.reproduce.seeds import attach_seeds, first_stage
from experiments.reproduce.stats import plateaued, select_confirmed
from experiments.reproduce.train import train_command


def read_blind_floor(path: Path) -> dict[str, dict[str, Any]]:
    """{task: blind floor record for summary.json} from the blind-floor command's JSON."""
    if not path.exists():
        return {}
    out = {}
    for task, r in json.loads(path.read_text()).items():
        n = int(r["n_episodes"])
        k = sum(map(bool, r["successes"])) if "successes" in r else round(r["pc_success"] * n / 100)
        out[task] = {
            "pc_success": round(100 * k / n, 1),
            "ci95": list(wilson_interval(k, n)),
            "n_episodes": n,
            "seed": r.get("seed"),
            "seeds": f"{r['seed']}..{r['seed'] + n - 1}" if r.get("seed") is not None else None,
            "failures": r.get("failures", {}),
            "dataset": repo_relative(r.get("dataset"), REPO),
        }
    return out


def model_facts(run_dir: Path) -> dict[str, Any]:
    """image_shape (C, H, W as the policy sees it) and backbone from the last checkpoint's config.json."""
    ckpts = checkpoints(run_dir)
    path = ckpts[-1][1] / "config.json" if ckpts else None
    if path is None or not path.exists():
        return {"image_shape": None, "backbone": None, "backbone_weights": None}
    cfg = json.loads(path.read_text())
    shape = next(
        (f["shape"] for f in (cfg.get("input_features") or {}).values() if f.get("type") == "VISUAL"), None
    )
    if shape is not None and cfg.get("resize_shape"):
        shape = [shape[0], *cfg["resize_shape"]]
    return {
        "image_shape": shape,
        "backbone": cfg.get("vision_backbone"),
        "backbone_weights": cfg.get("pretrained_backbone_weights"),
    }


def files_of(entry: dict[str, Any]) -> list[str]:
    """The results/ files (repo-relative) a summary entry points at: eval_info copies and its video."""
    files = list(entry.get("eval_info") or [])
    for key in ("test", "test_latent_prior"):
        files += [rec["eval_info"] for rec in (entry.get(key) or {}).values() if rec and rec.get("eval_info")]
    return files + ([entry["video"]] if entry.get("video") else [])


def copy_portable(src: Path, dst: Path) -> None:
    """Copy src to dst atomically; a JSON file (lerobot-eval's eval_info.json lists its videos by
    absolute path) has every absolute path under the repo rewritten repo-relative on the way, so
    nothing committed under results/ names this machine's directories."""
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(dst.name + ".tmp")
    if src.suffix == ".json":
        tmp.write_text(repo_relative_text(src.read_text(), REPO))
    else:
        shutil.copyfile(src, tmp)
    tmp.replace(dst)


def make_portable(path: Path) -> None:
    """Rewrite a results/ JSON file another stage wrote (the blind floor's records name their dataset
    by the absolute --root they were given) with repo-relative paths."""
    if path.exists() and (text := path.read_text()) != (portable_text := repo_relative_text(text, REPO)):
        write_atomic(path, portable_text)


def rank(order: tuple[str, ...], key: str) -> int:
    """Position of key in order; unknown keys sort last."""
    return order.index(key) if key in order else len(order)


def stage_collect(a: Args) -> None:
    """Summarise every evaluation; copy each eval_info.json (and the reported checkpoint's first
    episode video) into results/ so every committed number can be checked without the ignored
    outputs/ tree."""
    summary: dict[str, dict[str, Any]] = {}
    copies: list[tuple[Path, Path]] = []
    floors = read_blind_floor(a.results_dir / "blind_floor.json")
    # Always every task and policy found on disk, whatever --tasks/--policies say: summary.json
    # is rewritten whole, so collecting a subset would silently drop the other results.
    for task, pol in pairs(dataclasses.replace(a, tasks=list(TASKS), policies=list(POLICIES))):
        run_dir = run_dir_of(a, task, pol)
        val = evaluations(run_dir / "eval", VAL_SEED)
        if not val:
            continue
        tests = evaluations(run_dir / "test", TEST_SEED)
        with_prior = a.prior_test and pol in LATENT_PRIOR_POLICIES
        prior = evaluations(run_dir / "test_prior", TEST_SEED) if with_prior else None
        ckpts = checkpoints(run_dir)
        root = dataset_root(a, task, space_of(pol))
        info = (
            json.loads((root / "meta" / "info.json").read_text())
            if (root / "meta" / "info.json").exists()
            else {}
        )
        cfg_path = run_dir / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
        train_cfg = json.loads(cfg_path.read_text()) if cfg_path.exists() else {}
        launch = json.loads(launch_record(run_dir).read_text()) if launch_record(run_dir).exists() else {}
        run_args = dataclasses.replace(
            a,
            steps=train_cfg.get("steps", a.steps),
            batch_size=train_cfg.get("batch_size", a.batch_size),
            save_freq=train_cfg.get("save_freq", a.save_freq),
            num_workers=train_cfg.get("num_workers", a.num_workers),
            preset=launch.get("preset", a.preset),
            pretrained_weights=launch.get("pretrained_weights", a.pretrained_weights),
        )
        hours, hours_at = train_hours([train_log(run_dir)])
        points = list(val.values())
        extra_flags = f" --preset {run_args.preset}" if run_args.preset != "cpu" else ""
        if run_args.pretrained_weights != "default":
            extra_flags += f" --pretrained-weights {run_args.pretrained_weights}"
        sessions = launch.get("sessions") or [{}]
        newest = max(p.eval_info.stat().st_mtime for p in [*points, *tests.values(), *(prior or {}).values()])
        meta = {
            "train_steps": last_step(run_dir),
            "batch_size": train_cfg.get("batch_size", a.batch_size),
            "n_demos": info.get("total_episodes"),
            "eval_seeds": f"{VAL_SEED}..{VAL_SEED + points[-1].n_episodes - 1}",
            # The exact lerobot-train command that started the run (else rebuilt from its saved config).
            "command": launch.get("command") or portable(train_command(run_args, task, pol)),
            "preset": launch.get("policy_preset"),
            "reproduce": f"python -m experiments.reproduce train --tasks {task} --policies {pol} "
            f"--steps {run_args.steps} --batch-size {run_args.batch_size} --save-freq {run_args.save_freq}"
            f"{extra_flags}",
            "checkpoints": rel(run_dir / "checkpoints"),
            # When the newest evaluation ran (not when collect ran: results gather over sessions).
            "date": dt.date.fromtimestamp(newest).isoformat(),
            "hardware": sessions[-1].get("hardware", f"{os.cpu_count()} CPU cores, no GPU"),
            "train_hours": hours,
            **model_facts(run_dir),
            "blind_floor": floors.get(task),
        }
        if start := first_stage(run_dir):  # a second stage: what its first cost is part of its cost
            meta["first_stage"] = start
        confirmed = evaluations(run_dir / "eval_confirm", VAL_SEED)
        chosen = select_confirmed(points, confirmed) if confirmed else None
        entry = summarise(
            points,
            meta,
            tests,
            prior,
            final_step=ckpts[-1][0] if ckpts else None,
            hours_at_step=hours_at,
            chosen=chosen,
            plateau=plateaued(points, chosen) if chosen else None,
        )
        if confirmed:
            entry["selection"]["confirmed"] = [
                {"step": c.step, "pc_success": round(c.pc_success, 1), "n_episodes": c.n_episodes}
                for c in sorted(confirmed.values(), key=lambda c: c.step)
            ]
            for c in confirmed.values():
                copies.append(
                    (c.eval_info, a.results_dir / "eval_confirm" / task / pol / f"{c.step:06d}.json")
                )
        if entry["final_step"] != entry["train_steps"]:
            print(
                f"[collect] {task}/{pol}: trained to step {entry['train_steps']} but the last evaluated "
                f"checkpoint is step {entry['final_step']}; 'final' refers to step {entry['final_step']}"
            )
        print(
            f"[collect] {task}/{pol}: plateau={entry['plateau']} "
            f"(validation {[c['pc_success'] for c in entry['curve'][-3:]]} at steps "
            f"{[c['step'] for c in entry['curve'][-3:]]})"
        )
        dest = a.results_dir
        kept = [(pt.eval_info, dest / "eval" / task / pol / f"{pt.step:06d}.json") for pt in points]
        entry["eval_info"] = [rel(dst) for _, dst in kept]
        for key, sub, evals in (("test", "test", tests), ("test_latent_prior", "test_prior", prior or {})):
            for pt in evals.values():
                dst = dest / sub / task / pol / f"{pt.step:06d}.json"
                kept.append((pt.eval_info, dst))
                for rec in (entry.get(key) or {}).values():
                    if rec and rec["step"] == pt.step:
                        rec["eval_info"] = rel(dst)
        shown = tests.get(entry["selection"]["best_step"]) or points[-1]
        videos = sorted((shown.eval_info.parent / "videos").glob("*/eval_episode_0.mp4"))
        if videos:
            kind = "_test" if shown in tests.values() else ""
            kept.append((videos[0], dest / "videos" / f"{task}_{pol}{kind}_step{shown.step}.mp4"))
            entry["video"] = rel(kept[-1][1])
        copies += kept
        summary.setdefault(task, {})[pol] = entry
    # A run whose directory is gone (outputs/ lost with the machine, or the run made elsewhere)
    # keeps the entry an earlier collect wrote, marked carried_over: nothing measured is lost
    # when a run moves or stops. `collect --forget TASK/POLICY` drops one for good.
    summary_path = a.results_dir / "summary.json"
    previous = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    kept_files: set[Path] = set()
    for task, entries in previous.items():
        for pol, old in entries.items():
            gone = not run_dir_of(a, task, pol).exists()
            if pol in summary.get(task, {}) or not gone or f"{task}/{pol}" in a.forget:
                continue
            print(f"[collect] {task}/{pol}: {rel(run_dir_of(a, task, pol))} is gone; keeping its entry")
            summary.setdefault(task, {})[pol] = {**old, "carried_over": True}
            files = [(REPO / f).resolve() for f in files_of(old)]
            if missing := [str(f) for f in files if not f.exists()]:
                print(f"[collect] {task}/{pol}: the kept entry points at missing files: {missing}")
            kept_files |= set(files)
    if not summary:
        print("[collect] nothing to collect yet")
        return
    # One order, whichever runs are on this machine: tables and plots follow TASKS and POLICIES.
    summary = {
        task: dict(sorted(summary[task].items(), key=lambda kv: rank(POLICIES, kv[0])))
        for task in sorted(summary, key=lambda t: rank(TASKS, t))
    }
    if a.dry_run:  # show what would be written, leave results/ untouched
        print(markdown_table(summary))
        return
    a.results_dir.mkdir(parents=True, exist_ok=True)
    for src, dst in copies:
        copy_portable(src, dst)
    # Other training seeds, pooled tests, the history effect and the comparison: read from the
    # copies just written (and carried-over entries' files); other seeds' files are copied too.
    copies += attach_seeds(a, summary, copy_portable, previous)
    make_portable(a.results_dir / "blind_floor.json")
    # Copies that back no number in summary.json (a forgotten entry, a checkpoint no longer
    # reported) are removed, so results/ stays one consistent snapshot (git keeps the history).
    wanted = {dst.resolve() for _, dst in copies} | kept_files
    for sub in ("eval", "eval_confirm", "test", "test_prior", "videos"):
        files = (p for p in (a.results_dir / sub).rglob("*") if p.is_file())
        for stale in sorted(p for p in files if p.resolve() not in wanted):
            print(f"[collect] removing {rel(stale)}: no entry of summary.json uses it")
            stale.unlink()
    summary = repo_relative(summary, REPO)  # entries carried over from older collects included
    write_atomic(summary_path, json.dumps(summary, indent=2) + "\n")
    write_atomic(a.results_dir / "table.md", markdown_table(summary))
    for p in [*plot_curves(summary, a.results_dir), plot_headline(summary, a.results_dir)]:
        print(f"[collect] wrote {p}")
    print(markdown_table(summary))
