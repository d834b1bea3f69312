"""Regenerate every results table in README.md and docs/ (and the tables under results/) from the
committed JSON in results/.

    python -m experiments.docs            # rewrite the generated blocks and tables, redraw every figure
    python -m experiments.docs --check    # exit 1, naming the files, if any differs from the JSON

In a Markdown file a generated table sits between two marker lines,

    <!-- generated:NAME from results/X.json by `python -m experiments.docs`; edit the JSON, not this -->
    ...
    <!-- /generated -->

and everything outside the markers is hand-written prose. The tables are rendered by the same
functions that write results/table.md, recipe.md, robustness.md (`experiments.reproduce.results`,
`experiments.sweeps.recipe_table`, `lerobot_ghcbc.evaluation.robustness`), so a table in the README
can never drift from its results/ file. The figures the docs show (results/headline.png, each
summary's `<task>_success_vs_step.png`, results/recipe.png) are redrawn from the same JSON; `--check`
compares the text only (a PNG's bytes depend on the matplotlib build), so that
`tests/experiments/test_docs.py` can compare the committed files with what this produces.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from experiments.reproduce import results as res
from experiments.sweeps import recipe_table

REPO = Path(__file__).resolve().parents[1]
COMMAND = "python -m experiments.docs"
BLOCK = re.compile(r"<!-- generated:(?P<name>[\w.-]+)[^\n]*-->\n(?P<body>.*?)<!-- /generated -->", re.DOTALL)

# The experiment folders whose summary.json holds one run each (results/<name>/).
EXPERIMENTS = ("basketball_frozen_batch_norm", "sort_frozen_batch_norm", "sort_carry040", "sort_steps30000")


def load(rel: str) -> Any:
    return json.loads((REPO / rel).read_text())


def robustness_table(results: dict[str, Any]) -> str:
    from lerobot_ghcbc.evaluation.robustness import table  # imports the library (torch): only when used

    return table(results)


# ------------------------------------------------------------------------ tables with no .md of their own


def _fmt(x: float | None, spec: str) -> str:
    return "n/a" if x is None else format(x, spec)


def _dash(x: float | None) -> str:
    """A ratio to ACT; "–" on ACT's own row."""
    return "–" if x is None else f"{x:.2f}"


def p_text(p: float) -> str:
    """A p-value in a table: three decimals, or a bound where those would print 0.000."""
    return "< 0.001" if p < 0.001 else f"{p:.3f}"


def expert_success_table(data: dict[str, Any]) -> str:
    out = [
        "| task | seeds | success | episode length, mean / max (steps at 20 Hz) | largest joint change per step "
        "| env step limit |",
        "|---|---|---|---|---|---|",
    ]
    for task, r in data.items():
        seeds = f"{r['first_seed']}-{r['first_seed'] + r['num_seeds'] - 1}"
        length = r["episode_length"]
        out.append(
            f"| {task} | {seeds} | {100 * r['success_rate']:.0f} % | {length['mean']:.1f} / {length['max']} | "
            f"{r['max_joint_step_rad']:.3f} rad | {r['env_step_limit']} |"
        )
    return "\n".join(out) + "\n"


def record_speed_table(data: dict[str, Any]) -> str:
    out = [
        "| task | episodes | time | episodes/s | frames | seeds tried / failed | disk |",
        "|---|---|---|---|---|---|---|",
    ]
    for task, r in data["tasks"].items():
        out.append(
            f"| {task} | {r['episodes']} | {r['seconds']:.1f} s | {r['episodes_per_s']:.2f} | {r['frames']} | "
            f"{r['seeds_tried']} / {r['seeds_failed']} | {r['size_mb']:.1f} MB |"
        )
    return "\n".join(out) + "\n"


def env_speed_table(data: dict[str, Any]) -> str:
    cols: list[tuple[str, str]] = []
    rows: dict[str, dict[tuple[str, str], float]] = {}
    for r in data["rows"]:
        col = (r["lighting"], r["action_space"])
        cols += [] if col in cols else [col]
        rows.setdefault(r["task"], {})[col] = r["steps_per_s"]
    out = [
        "| task (env steps/s) | " + " | ".join(f"{light}, {space}" for light, space in cols) + " |",
        "|---|" + "---|" * len(cols),
    ]
    out += [
        f"| {task} | " + " | ".join(_fmt(cells.get(c), ".0f") for c in cols) + " |"
        for task, cells in rows.items()
    ]
    return "\n".join(out) + "\n"


def end_to_end_table(data: dict[str, Any]) -> str:
    rows = data["end_to_end_train"]
    first = rows[0] if rows else {}
    out = [
        f"| `lerobot-train` end to end ({first.get('timed_steps')} steps after {first.get('warmup_steps')} "
        f"warm-up, `--num_workers={first.get('num_workers')}`, {first.get('video_backend')}) | steps/s "
        "| first epoch steps/s | ratio to ACT | first-epoch ratio |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        out.append(
            f"| {r['label']} | {r['steps_per_s']:.2f} | {r['steps_per_s_first_epoch']:.2f} | "
            f"{_dash(r.get('ratio_to_act'))} | {_dash(r.get('ratio_to_act_first_epoch'))} |"
        )
    return "\n".join(out) + "\n"


def latency_table(data: dict[str, Any]) -> str:
    out = [
        "| `select_action`, 200-step rollout, temporal ensembling | median ms (own process) | p99 ms "
        "| ratio to ACT (own processes) | paired ratio to ACT (quartiles) |",
        "|---|---|---|---|---|",
    ]
    for r in data["select_action_latency"]:
        paired = r.get("paired_ratio_to_act")
        quart = r.get("paired_ratio_quartiles")
        paired_cell = "–" if paired is None else f"{paired:.2f} ({quart[0]:.2f}-{quart[1]:.2f})"
        out.append(
            f"| {r['label']} | {r['median_ms']:.1f} | {r['p99_ms']:.1f} | "
            f"{_dash(r.get('ratio_to_act'))} | {paired_cell} |"
        )
    return "\n".join(out) + "\n"


def loading_table(data: dict[str, Any]) -> str:
    rows: dict[str, dict[int, str]] = {}
    workers: list[int] = []
    first = data["data_loading"][0] if data["data_loading"] else {}
    for r in data["data_loading"]:
        label, _, n = r["label"].rpartition(", num_workers=")
        n = int(n)
        workers += [] if n in workers else [n]
        cell = "error" if r.get("items_per_s") is None else f"{r['items_per_s']:.0f}"
        rows.setdefault(label, {})[n] = cell
    out = [
        f"| data loading, items/s (batch {first.get('batch_size')}, action window {first.get('action_window')}) | "
        + " | ".join(f"num_workers={n}" for n in workers)
        + " |",
        "|---|" + "---|" * len(workers),
    ]
    out += [
        f"| {label} | " + " | ".join(cells.get(n, "") for n in workers) + " |"
        for label, cells in rows.items()
    ]
    return "\n".join(out) + "\n"


def throughput_table(data: dict[str, Any]) -> str:
    """lerobot-train wall-clock throughput per variant, and the trunk alone by memory format."""
    out = [
        f"| `lerobot-train`, GHCBC cpu preset, batch 8 ({data['timed_steps']} steps after {data['warmup_steps']} "
        "warm-up, wall clock) | runs | steps/s (all runs) | samples/s | ratio to `--num_workers=1` |",
        "|---|---|---|---|---|",
    ]
    for r in data["lerobot_train"]:
        per_run = r.get("per_run_steps_per_s")
        runs = (
            f"{r['runs']} ({' + '.join(f'{x:.2f}' for x in per_run)} steps/s)" if per_run else str(r["runs"])
        )
        out.append(
            f"| {r['label']} | {runs} | {r['steps_per_s']:.2f} | {r['samples_per_s']:.1f} | "
            f"{r['ratio_to_num_workers_1']:.2f} |"
        )
    out += [
        "",
        "| trunk alone (ResNet-18, GroupNorm, batch 8, forward + backward + AdamW) | ms per step |",
        "|---|---|",
    ]
    out += [
        f"| {t['threads']} thread(s), {t['memory_format']} | {t['ms_per_step']:.0f} |"
        for t in data["trunk_only"]
    ]
    return "\n".join(out) + "\n"


def block_cost_table(data: dict[str, Any], rows: list[tuple[str, float]]) -> str:
    """A step-cost benchmark of alternating blocks (benchmarks/compile_cost.py and the like): ms per
    step of each variant, then the speed-up of the second over the first."""
    head = (
        f"| GHCBC training step, batch 8, {data['threads']} thread(s), {data['rounds']} alternating blocks "
        f"of {data['steps_per_block']} steps | ms per step (median of blocks) |"
    )
    lines = [head, "|---|---|", *(f"| {label} | {ms:.0f} |" for label, ms in rows)]
    return "\n".join([*lines, f"| speed-up | {data['speedup']:.2f} x |"]) + "\n"


def compile_table(data: dict[str, Any]) -> str:
    """Eager against torch.compile per training step (benchmarks/compile_cost.py)."""
    compiled = f"`torch.compile` (trunk and core network), after a first pass of {data['first_compiled_pass_s']:.0f} s"
    return block_cost_table(
        data, [("eager", data["eager_ms_per_step"]), (compiled, data["compiled_ms_per_step"])]
    )


def share(report: dict[str, Any]) -> str:
    """The CPU the quickstart had: all of it, or the share `benchmarks/slow_instance.py` left it."""
    cpu_share = report.get("cpu_share", 1.0)
    return "all" if cpu_share >= 1 else f"{cpu_share * 100:.0f} % (emulated slower instance)"


def quickstart_table(reports: dict[str, Any]) -> str:
    """Each measured `bash examples/quickstart.sh` (its quickstart_report.json, copied to
    results/quickstart/run_<date>.json), one row per run, oldest first."""
    rows = [
        "| date | cores | CPU share | demos | preset | steps | recording | training (steps/s with start-up) "
        "| evaluation | total | success (episodes) | blind floor |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for path, data in sorted(reports.items(), key=lambda kv: kv[1]["date"]):
        t = data["seconds"]
        if min(t["record"], t["train"], t["evaluate"]) < 0:
            raise SystemExit(
                f"{path}: a quickstart report with reused phases (-1 s) has no full time; measure a fresh OUT"
            )
        rows.append(
            f"| {data['date'][:10]} | {data['cpu_cores']} | {share(data)} | {data['demos']} | `{data['preset']}` "
            f"| {data['steps']} "
            f"| {t['record']} s "
            f"| {t['train'] / 60:.1f} min ({data['steps'] / t['train']:.2f}) | {t['evaluate']} s | {t['total'] / 60:.1f} min "
            f"| {data['pc_success']:.0f} % ({data['n_episodes']}) | {data['blind_floor_pc_success']:.0f} % |"
        )
    return "\n".join(rows) + "\n"


def quickstart_attempts_table(data: dict[str, Any]) -> str:
    """The cheaper quickstart recipes tried (results/quickstart/attempts.json), each success read
    from the eval file it names."""
    preset = "$(python -m lerobot_ghcbc.presets cpu)"
    out = ["| steps | flags beyond the `cpu` preset | success (episodes, seeds 100000..) |", "|---|---|---|"]
    for a in data["attempts"]:
        overall = load(a["eval_info"])["overall"]
        extra = a["flags"].replace(preset, "").strip() or "none"
        out.append(f"| {a['steps']} | `{extra}` | {overall['pc_success']:.0f} % ({overall['n_episodes']}) |")
    return "\n".join(out) + "\n"


def test_times_table(data: dict[str, Any]) -> str:
    out = ["| test tier | tests passed | wall time |", "|---|---|---|"]
    out += [
        f"| {label} | {r.get('passed', 0)} | {r['seconds']:.0f} s |" for label, r in data["tiers"].items()
    ]
    return (
        "\n".join(out)
        + f"\n\nSpeed-up on {data['hardware'].split(',')[0]}: {data['speedup']:.2f} x ({data['date'][:10]}).\n"
    )


def eval_jobs_table(data: dict[str, Any]) -> str:
    """benchmarks/eval_jobs.py: one evaluation on every core against several side by side."""
    side = next(k for k in data if k.endswith("_evals_side_by_side"))
    jobs = side.split("_")[0]
    one, many = data["one_eval_all_threads"], data[side]
    return (
        f"| `lerobot-eval`, {data['task']}, {data['episodes_per_eval']} episodes each | wall time | episodes per minute |\n"
        "|---|---|---|\n"
        f"| one evaluation, torch's default threads | {one['seconds']:.0f} s | {one['episodes_per_min']:.2f} |\n"
        f"| {jobs} evaluations side by side, {many['threads_each']} thread(s) each | {many['seconds']:.0f} s "
        f"| {many['episodes_per_min']:.2f} |\n"
        f"\nRatio: {data['ratio']:.2f} x the episodes per minute ({data['hardware']}, {data['date']}).\n"
    )


def seeds_table(summary: dict[str, Any]) -> str:
    """Per task: GHCBC and the stronger baseline pooled over training seeds, the per-seed
    differences, and the history test (encoder z against z = 0 on the same test episodes)."""
    rows = [
        "| task | seeds | GHCBC, pooled test | stronger baseline, pooled test | difference per seed (mean, 95 % CI over seeds) | encoder z / z = 0 | discordant (z only / zero only) | McNemar p |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for task, entries in summary.items():
        g = entries.get("ghcbc") or {}
        pooled, comp, hist = g.get("pooled_test"), g.get("comparison"), g.get("history_effect")
        if not pooled or not comp:
            continue
        base = entries[comp["stronger_baseline"]]["pooled_test"]
        diff = comp["per_seed_difference"]
        ci = f", {diff['ci95'][0]:+.1f} to {diff['ci95'][1]:+.1f}" if diff and "ci95" in diff else ""
        per_seed = (
            " / ".join(f"{d:+.1f}" for d in diff["per_seed"]) + f" (mean {diff['mean']:+.1f}{ci})"
            if diff
            else "no training seed tested for both"
        )
        history = ("–", "–", "–") if not hist else (
            f"{hist['pc_encoder_z']:.0f} / {hist['pc_zero_z']:.0f} %", f"{hist['discordant'][0]} / {hist['discordant'][1]}",
            p_text(hist['p_value']),
        )  # fmt: skip
        rows.append(
            f"| {task} | {pooled['n_seeds']} | {pooled['pc_success']:.0f} % ({pooled['ci95'][0]:.0f}–"
            f"{pooled['ci95'][1]:.0f}), n = {pooled['n_episodes']} | {comp['stronger_baseline']} "
            f"{base['pc_success']:.0f} % ({base['ci95'][0]:.0f}–{base['ci95'][1]:.0f}) | {per_seed} "
            f"| {history[0]} | {history[1]} | {history[2]} |"
        )
    return "\n".join(rows) + "\n"


def seed_curves_table(summary: dict[str, Any]) -> str:
    """Per task, policy and training seed: the validation success at each checkpoint (the first
    seed's curve is the entry's own, the others' are in `per_seed`), so seeds compare at equal steps."""
    curves: list[tuple[str, str, int, dict[int, float]]] = []
    for task, entries in summary.items():
        for policy, entry in entries.items():
            seeds = entry.get("per_seed") if isinstance(entry, dict) else None  # e.g. a task's comparison
            if not seeds:
                continue
            first = {c["step"]: c["pc_success"] for c in entry.get("curve", [])}
            curves.append((task, policy, seeds[0]["seed"], first))
            curves += [
                (task, policy, rec["seed"], {c["step"]: c["pc_success"] for c in rec.get("curve", [])})
                for rec in seeds[1:]
            ]
    steps = sorted({step for *_, curve in curves for step in curve})
    rows = [
        "| task | policy | training seed | " + " | ".join(str(s) for s in steps) + " |",
        "|---|---|---|" + "---|" * len(steps),
    ]
    for task, policy, seed, curve in curves:
        cells = " | ".join(f"{curve[s]:.0f}" if s in curve else "–" for s in steps)
        rows.append(f"| {task} | {policy} | {seed} | {cells} |")
    return "\n".join(rows) + "\n"


def seed_tests_table(summary: dict[str, Any]) -> str:
    """Per task, policy and training seed: the checkpoint chosen on validation and its test (100
    episodes, seeds 200000..), for GHCBC also with z = 0 on the same episodes and that seed's paired test."""
    rows = [
        "| task | policy | training seed | selected step | test % (95 % CI), n | z = 0 % | discordant (z only / zero only) | McNemar p | final step: test % |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for task, entries in summary.items():
        for policy, entry in entries.items():
            for rec in (entry.get("per_seed") or []) if isinstance(entry, dict) else []:
                test, zero, effect = rec.get("test"), rec.get("test_zero_z"), rec.get("history_effect")
                if not test:
                    continue
                lo, hi = res.wilson_interval(
                    round(test["pc_success"] * test["n_episodes"] / 100), test["n_episodes"]
                )
                paired = (
                    (f"{effect['discordant'][0]} / {effect['discordant'][1]}", p_text(effect["p_value"]))
                    if effect
                    else ("–", "–")
                )
                final = rec.get("test_final")
                final_cell = f"{rec['final_step']}: {final['pc_success']:.0f}" if final else "–"
                rows.append(
                    f"| {task} | {policy} | {rec['seed']} | {rec['selected_step']} | {test['pc_success']:.0f} "
                    f"({lo:.0f}–{hi:.0f}), {test['n_episodes']} | {'–' if not zero else format(zero['pc_success'], '.0f')} | {paired[0]} | {paired[1]} | {final_cell} |"
                )  # fmt: skip
    return "\n".join(rows) + "\n"


def steps_cell(r: dict[str, Any]) -> str:
    """Steps trained, and the run's budget (`--steps` of its driver command) while it is short of it."""
    budget = re.search(r"--steps[ =](\d+)", r.get("command", "") + " " + r.get("reproduce", ""))
    if budget and int(budget[1]) > r["train_steps"]:
        return f"{r['train_steps']} of {budget[1]} (unfinished)"
    return str(r["train_steps"])


def curve_cell(r: dict[str, Any]) -> str:
    """A run's validation curve in one cell: "step: %, step: %, ..."."""
    return ", ".join(f"{p['step']}: {p['pc_success']:.0f}" for p in r["curve"])


def frozen_trunk_cost_table(data: dict[str, Any]) -> str:
    """The full training step against one with a frozen trunk (benchmarks/frozen_trunk_cost.py)."""
    return block_cost_table(
        data,
        [
            ("trunk trained (forward + backward)", data["full_ms_per_step"]),
            (
                "trunk frozen (`--policy.freeze_backbone=true`: forward only)",
                data["frozen_trunk_ms_per_step"],
            ),
        ],
    )


CAMERA_ARMS = {"wrist": "wrist only", "wrist_external": "wrist + external"}


def cameras_table(summaries: dict[str, Any]) -> str:
    """Issue 35's camera comparison: one row per arm (results/cameras/<arm>/summary.json) with its
    validation curve, the checkpoint chosen on it and that checkpoint's test result."""
    rows = [
        "| cameras | validation % by step (20 episodes each) | chosen step | test at chosen step % (95 % CI), n "
        "| its failures | test at the final step % (95 % CI) | train h (side by side) |",
        "|---|---|---|---|---|---|---|",
    ]
    for arm, label in CAMERA_ARMS.items():
        entries = summaries.get(f"results/cameras/{arm}/summary.json")
        r = (entries or {}).get("basketball", {}).get("ghcbc")
        if not r:
            continue
        curve = curve_cell(r)
        test = res.result_of(r)
        n = f", n = {test['n_episodes']}" if test else ""
        fails = (
            res._failures(test["failures"], test["n_episodes"], test.get("timeout_over_goal"))
            if test
            else "–"
        )
        hours = r["curve"][-1].get("train_hours")
        rows.append(
            f"| {label} | {curve} | {r['best_step']} | {res._pct(test)}{n} | {fails} "
            f"| {res._pct(res.result_of(r, 'final'))} @{r['final_step']} | {_fmt(hours, '.2f')} |"
        )
    return "\n".join(rows) + "\n"


AUGMENTATION_RUN = re.compile(r"results/augmentation/(?P<arm>[^/]+)/summary\.json$")


def augmentation_table(summaries: dict[str, Any]) -> str:
    """Issue 33 item 1, one row per arm of experiments/sweeps/augmentation.sh and policy: its
    validation curve (the arms never see the test seeds), its best checkpoint with the Wilson
    interval, and its training hours (wall time; arms trained side by side say so in the docs)."""
    from lerobot_ghcbc.policy.backbones import BACKBONE_NORMS  # the suffix NORM adds to an arm's name

    rows = [
        "| task | policy | augmentation | trunk norm | steps | validation % by step (20 episodes each) "
        "| best % (95 % CI) @ step | train h |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for path, data in sorted(summaries.items()):
        m = AUGMENTATION_RUN.match(path)
        if not m:
            continue
        for task, entries in data.items():
            arm = re.sub(r"_steps\d+$", "", m["arm"].removeprefix(f"{task}_"))  # `steps` has it
            kl = re.search(r"_free(?P<free>[^_]+)_beta(?P<beta>[^_]+)$", arm)  # BETA/FREE_NATS set
            arm = arm[: kl.start()] if kl else arm
            norm = next((n for n in BACKBONE_NORMS if arm.endswith(f"_{n}")), None)
            arm = arm.removesuffix(f"_{norm}") if norm else arm
            arm = f"{arm}, β = {kl['beta']}, free nats {kl['free']}" if kl else arm
            for pol, r in entries.items():
                curve = curve_cell(r)
                lo, hi = r["ci95_best"]
                rows.append(
                    f"| {task} | {pol} | {arm} | {norm or 'preset'} | {steps_cell(r)} | {curve} "
                    f"| {r['best']:.0f} ({lo:.0f}–{hi:.0f}) @{r['best_step']} "
                    f"| {_fmt(r['curve'][-1].get('train_hours'), '.2f')} |"
                )
    return "\n".join(rows) + "\n"


FROZEN_TRUNK_RUN = re.compile(
    r"results/frozen_trunk/(?P<run>[^/]+)_(?P<trunk>frozen|trained)(?:_lr(?P<lr>[^_/]+))?_steps\d+/summary\.json$"
)


def frozen_trunk_table(summaries: dict[str, Any]) -> str:
    """Issue 33 item 1, one row per second stage of experiments/sweeps/frozen_trunk.sh: the stage-1
    run it starts from, whether its trunk trains, its learning rate (a fresh cosine from the preset's
    peak, or the sweep's constant LR), its validation curve (steps counted from the
    stage's own start), its best checkpoint with the Wilson interval and its training hours, its own
    and its first stage's up to the checkpoint it started from (n/a where that run's log is gone)."""
    rows = [
        "| task | policy | from stage 1 | trunk | learning rate | steps | validation % by step (20 episodes each) "
        "| best % (95 % CI) @ step | train h, stage 2 + stage 1 |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for path, data in sorted(summaries.items()):
        if not (m := FROZEN_TRUNK_RUN.match(path)):
            continue
        for task, entries in data.items():
            for policy, r in entries.items():
                stage1 = m["run"].removeprefix(f"{task}_")
                rate = f"constant {m['lr']}" if m["lr"] else "fresh cosine"
                runs = [(policy, r, r["curve"][-1].get("train_hours"))]
                for seed in r.get("per_seed", []):  # other training seeds: their records carry a curve
                    if seed.get("curve"):
                        runs.append((f"{policy} (seed {seed['seed']})", seed, seed.get("train_hours")))
                for name, run, hours in runs:
                    if run is r:  # the default seed: the driver's own selection
                        best, (lo, hi), steps = (r["best"], r["best_step"]), r["ci95_best"], steps_cell(r)
                    else:  # the seed record's step is chosen on its curve the same way
                        point = next(p for p in run["curve"] if p["step"] == run["selected_step"])
                        n = point["n_episodes"]
                        best = (point["pc_success"], point["step"])
                        lo, hi = res.wilson_interval(round(point["pc_success"] * n / 100), n)
                        steps = str(run["curve"][-1]["step"])
                    first = (run.get("first_stage") or {}).get("train_hours")
                    rows.append(
                        f"| {task} | {name} | {stage1} | {m['trunk']} | {rate} | {steps} | {curve_cell(run)} "
                        f"| {best[0]:.0f} ({lo:.0f}–{hi:.0f}) @{best[1]} "
                        f"| {_fmt(hours, '.2f')} + {_fmt(first, '.2f')} |"
                    )
    return "\n".join(rows) + "\n"


def best_recipes_table(files: dict[str, Any]) -> str:
    """Issue 33 item 3, each policy with its own best recipe against the other's on the same test
    seeds (experiments/diagnostics/best_recipes.py, results/comparison/<task>_<pairing>.json): a
    row per training seed both were tested with, then those seeds pooled with the per-seed
    difference's t interval over seeds."""
    rows = [
        "| task | recipes (results/…): A; B | training seed | A @ step | B @ step | test % A / B (episodes) "
        "| discordant A only / B only | p (McNemar) | A − B, points |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for _, r in sorted(files.items()):
        (pa, pb), recipes = (
            r["policies"],
            "; ".join(str(Path(f).parent.relative_to("results")) for f in r["summaries"]),
        )
        lead = f"{r['task']} | {recipes}"  # the first two cells of each of its rows
        for s in r["per_seed"]:
            (a, b), (da, db) = s["pc_success"], s["discordant"]
            rows.append(
                f"| {lead} | {s['seed']} | {pa} @{s['steps'][0]} | {pb} @{s['steps'][1]} "
                f"| {a:.0f} / {b:.0f} ({s['n_episodes']}) | {da} / {db} | {p_text(s['p_value'])} | {a - b:+.0f} |"
            )
        if pool := r.get("pooled"):
            d = r["per_seed_difference"]
            ci = (
                f" (95 % CI {d['ci95'][0]:+.0f} to {d['ci95'][1]:+.0f})"
                if "ci95" in d
                else " (one seed: no interval)"
            )
            (a, b), (da, db) = pool["pc_success"], pool["discordant"]
            rows.append(
                f"| {lead} | pooled, {d['n_seeds']} seed(s) | {pa} | {pb} | {a:.0f} / {b:.0f} ({pool['n_episodes']}) "
                f"| {da} / {db} | {p_text(pool['p_value'])} | {d['mean']:+.0f}{ci} |"
            )
    return "\n".join(rows) + "\n"


def pairing_name(path: str, task: str, baseline: str) -> str:
    """What a comparison file's name says of A's recipe: results/comparison/<task>_<name>_vs_<B>.json."""
    stem = Path(path).stem.removeprefix(f"{task}_").removesuffix(f"_vs_{baseline}")
    return stem.replace("_", " ")


def seeds_headline_table(files: dict[str, Any]) -> str:
    """The README's across-seeds result: one row per comparison file (best_recipes.py), each
    policy's own recipe on the training seeds both were tested with, pooled, and the difference
    per seed."""
    rows = [
        "| task | GHCBC's recipe | training seeds | GHCBC, pooled test | stronger baseline (its own recipe), pooled test "
        "| GHCBC − baseline per seed, points | mean (95 % CI over seeds) |",
        "|---|---|---|---|---|---|---|",
    ]
    for path, r in sorted(files.items()):
        if not (pool := r.get("pooled")):  # no seed tested on both sides yet
            continue
        d = r["per_seed_difference"]
        pb, ((a, b), (ca, cb)) = r["policies"][1], (pool["pc_success"], pool["ci95"])
        ci = f" ({d['ci95'][0]:+.0f} to {d['ci95'][1]:+.0f})" if "ci95" in d else " (one seed)"
        rows.append(
            f"| {r['task']} | {r.get('label') or pairing_name(path, r['task'], pb)} | {d['n_seeds']} "
            f"| {a:.0f} % ({ca[0]:.0f}–{ca[1]:.0f}), n = {pool['n_episodes']} | {pb} {b:.0f} % ({cb[0]:.0f}–{cb[1]:.0f}) "
            f"| {' / '.join(f'{x:+.0f}' for x in d['per_seed'])} | {d['mean']:+.0f}{ci} |"
        )
    return "\n".join(rows) + "\n"


HISTORY_RUN = re.compile(r"results/history/(?P<run>[^/]+)/(?P<file>[^/]+)\.json$")


def paired_cells(hist: dict[str, Any]) -> tuple[str, str, str]:
    """The history table's test columns: success with z and with z = 0, discordant episodes, p."""
    return (
        f"{hist['pc_encoder_z']:.0f} / {hist['pc_zero_z']:.0f} ({hist['n_episodes']})",
        f"{hist['discordant'][0]} / {hist['discordant'][1]}",
        p_text(hist["p_value"]),
    )


def history_table(files: dict[str, Any]) -> str:
    """Issue 33 item 2, one row per checkpoint of each history run (results/history/<run>/): the HC
    latent's KL and what the decoder makes of it (latent_usage*.json), the checkpoint's validation
    success, and at the chosen step the paired test, encoder z against z = 0 (summary.json)."""
    rows = [
        "| run | step | KL, nats (dims active of 32) | L1 to the demos, z = mu / z = 0 (/ another sample's history) | chunk change against z = 0: z = mu (/ z sampled) "
        "| validation % (20 episodes) | test, encoder z / z = 0 % (n) | discordant (z only / zero only) | McNemar p |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    latent: dict[str, dict[int, dict[str, Any]]] = {}
    summaries: dict[str, dict[str, Any]] = {}
    pooled: dict[str, dict[str, Any]] = {}  # the paired test over every training seed of a run
    pairs: list[tuple[str, dict[str, Any]]] = []  # paired_*.json: experiments.diagnostics.paired_test
    for path, data in files.items():
        m = HISTORY_RUN.match(path)
        if not m:
            continue
        if m["file"] == "summary":
            entry = next(iter(data.values()), {}).get("ghcbc") or {}
            for rec in entry.get("per_seed", [])[1:]:  # other training seeds: their own curve and test
                view = {"curve": rec.get("curve", []), "best_step": rec["selected_step"]}
                summaries[f"{m['run']} (seed {rec['seed']})"] = {
                    **view,
                    "history_effect": rec.get("history_effect"),
                }
            effect = entry.get("history_effect") or {}
            if effect.get("n_seeds", 1) > 1:  # one row for all seeds' episodes together
                pooled[f"{m['run']} ({effect['n_seeds']} seeds pooled)"] = effect
            if entry.get("per_seed"):  # the default seed's rows show its own test, never another seed's
                entry = {**entry, "history_effect": entry["per_seed"][0].get("history_effect")}
            summaries[m["run"]] = entry
        elif m["file"].startswith("latent_usage"):
            seed = re.search(r"_seed(\d+)$", m["file"])  # another training seed's run (history.sh SEEDS)
            key = f"{m['run']} (seed {seed[1]})" if seed else m["run"]
            for c in data["checkpoints"]:
                latent.setdefault(key, {})[c["step"]] = c
        elif m["file"].startswith("paired_"):
            pairs.append((m["run"], data))
    for run in sorted(set(latent) | set(summaries) | set(pooled)):
        if run in pooled:
            rows.append(
                f"| {run} | each seed's | – | – | – | – | " + " | ".join(paired_cells(pooled[run])) + " |"
            )
            continue
        r = summaries.get(run, {})
        val = {p["step"]: p["pc_success"] for p in r.get("curve", [])}
        hist = r.get("history_effect") or {}
        for step in sorted(set(latent.get(run, {})) | set(val)):
            c = latent.get(run, {}).get(step)
            kl = f"{c['kl_total']:.2f} ({c['active_dims']})" if c else "–"
            l1 = f"{c['l1_encoder_z']:.4f} / {c['l1_zero_z']:.4f}" if c and "l1_encoder_z" in c else "–"
            if c and "l1_shuffled_history" in c:
                l1 += f" / {c['l1_shuffled_history']:.4f}"
            change = f"{c['action_change']:.4f}" if c and "action_change" in c else "–"
            if c and "action_change_sampled" in c:
                change += f" / {c['action_change_sampled']:.4f}"
            test = paired_cells(hist) if hist and step == r.get("best_step") else ("–", "–", "–")
            v = f"{val[step]:.0f}" if step in val else "–"
            rows.append(
                f"| {run} | {step} | {kl} | {l1} | {change} | {v} | {test[0]} | {test[1]} | {test[2]} |"
            )
    if pairs:
        rows += ["", "| run | paired test (same episodes) | seeds | success % | n | discordant | McNemar p |",
                 "|---|---|---|---|---|---|---|"]  # fmt: skip
        for run, d in sorted(pairs, key=lambda rd: (rd[0], rd[1]["a"]["label"], rd[1]["b"]["label"])):
            a, b = d["a"], d["b"]
            only = " / ".join(f"{k} {v}" for k, v in d["discordant"].items())
            rows.append(
                f"| {run} | {a['label']} vs {b['label']} | {d.get('seeds', '–')} | {a['pc_success']:.0f} / {b['pc_success']:.0f} "
                f"| {d['n_episodes']} | {only} | {p_text(d['p_value'])} |"
            )
    return "\n".join(rows) + "\n"


def history_information_table(files: dict[str, Any]) -> str:
    """Issue 33 item 2: what the demos' history window tells an MLP about the next chunk
    (experiments/diagnostics/history_information.py), one row per task and input set."""
    rows = [
        "| task | input set | held-out L1 (train) | minus `current` (95 % CI over episodes) | demos (frames), folds, seed |",
        "|---|---|---|---|---|",
    ]
    for data in files.values():
        for which, r in data["input_sets"].items():
            lo, hi = r["minus_current_ci95"]
            diff = "–" if which == "current" else f"{r['minus_current']:+.4f} ({lo:+.4f} to {hi:+.4f})"
            rows.append(
                f"| {data['task']} | `{which}` | {r['l1']:.4f} ({r['l1_train']:.4f}) | {diff} | "
                f"{data['n_episodes']} ({data['n_frames']}), {data['folds']}, {data['seed']} |"
            )
    return "\n".join(rows) + "\n"


# ------------------------------------------------------------------------------------------- targets


@dataclass(frozen=True)
class Table:
    """One generated table: `name` (the marker's), its JSON source and how it is rendered."""

    name: str
    source: str  # a JSON file, or a glob whose matches reach `render` as {path: data}
    render: Callable[[Any], str]

    def text(self) -> str:
        if "*" not in self.source:
            return self.render(load(self.source))
        return self.render(
            {str(p.relative_to(REPO)): load(str(p.relative_to(REPO))) for p in sorted(REPO.glob(self.source))}
        )


SUMMARY = "results/summary.json"
TABLES = {
    t.name: t
    for t in [
        Table("headline", SUMMARY, res.headline_table),
        Table("seeds", SUMMARY, seeds_table),
        Table("ablation", SUMMARY, res.ablation_table),
        Table("failures", SUMMARY, res.failures_table),
        Table("listing", SUMMARY, res.listing_table),
        Table("expert_success", "results/expert_success.json", expert_success_table),
        Table("robustness", "results/robustness.json", robustness_table),
        # The same suite on validation seeds (robustness.sh SEED=100000): where a recipe is chosen.
        Table("robustness_validation", "results/robustness_validation.json", robustness_table),
        Table("recipe", "results/recipe.json", lambda d: recipe_table.markdown(d["variants"])),
        Table("inference_variants", "results/basketball_inference_variants.json", robustness_table),
        Table("end_to_end", "results/benchmarks.json", end_to_end_table),
        Table("latency", "results/benchmarks.json", latency_table),
        Table("loading", "results/benchmarks.json", loading_table),
        Table("record_speed", "results/record_speed.json", record_speed_table),
        Table("train_throughput", "results/train_throughput.json", throughput_table),
        Table("compile_cost", "results/compile_cost.json", compile_table),
        Table("frozen_trunk_cost", "results/frozen_trunk_cost.json", frozen_trunk_cost_table),
        Table("frozen_trunk", "results/frozen_trunk/*/summary.json", frozen_trunk_table),
        Table("quickstart", "results/quickstart/run_*-*-*[0-9].json", quickstart_table),
        Table("quickstart_attempts", "results/quickstart/attempts.json", quickstart_attempts_table),
        Table("test_times", "results/test_times.json", test_times_table),
        Table("eval_jobs", "results/eval_jobs.json", eval_jobs_table),
        Table("env_speed", "results/env_speed.json", env_speed_table),
        Table("cameras", "results/cameras/*/summary.json", cameras_table),
        Table("history", "results/history/*/*.json", history_table),
        Table("seed_curves", "results/basketball_frozen_batch_norm/summary.json", seed_curves_table),
        Table("seed_tests", "results/basketball_frozen_batch_norm/summary.json", seed_tests_table),
        Table("seeds_basketball", "results/basketball_frozen_batch_norm/summary.json", seeds_table),
        Table("history_information", "results/history/history_information_*.json", history_information_table),
        Table("augmentation", "results/augmentation/*/summary.json", augmentation_table),
        Table("best_recipes", "results/comparison/*.json", best_recipes_table),
        Table("seeds_headline", "results/comparison/*.json", seeds_headline_table),
        *[Table(name, f"results/{name}/summary.json", res.markdown_table) for name in EXPERIMENTS],
    ]
}
# Files under results/ that are one table each, written by the stage that measured them and
# re-rendered here from the JSON beside them.
WHOLE_FILES = {
    "results/table.md": Table("table", SUMMARY, res.markdown_table),
    "results/recipe.md": TABLES["recipe"],
    "results/robustness.md": TABLES["robustness"],
    "results/robustness_validation.md": TABLES["robustness_validation"],
    "results/basketball_inference_variants.md": TABLES["inference_variants"],
    **{
        f"results/{name}/table.md": Table(name, f"results/{name}/summary.json", res.markdown_table)
        for name in EXPERIMENTS
    },
}
# Markdown files with generated blocks.
DOCS = (
    "README.md",
    "docs/results.md",
    "docs/experiments.md",
    "docs/performance.md",
    "docs/datasets.md",
    "docs/env.md",
)


def marker(table: Table) -> str:
    return (
        f"<!-- generated:{table.name} from {table.source} by `{COMMAND}`; edit the JSON, not this table -->"
    )


def render_blocks(text: str, path: str) -> str:
    """`text` with every generated block re-rendered; an unknown block name is an error."""

    def sub(m: re.Match[str]) -> str:
        table = TABLES.get(m["name"])
        if table is None:
            raise SystemExit(f"{path}: unknown generated block {m['name']!r}; known: {', '.join(TABLES)}")
        return f"{marker(table)}\n\n{table.text().strip()}\n\n<!-- /generated -->"

    return BLOCK.sub(sub, text)


def expected() -> dict[str, str]:
    """{repo-relative path: the text it should have} for every generated file."""
    out = {path: table.text() for path, table in WHOLE_FILES.items()}
    for path in DOCS:
        text = (REPO / path).read_text()
        if not BLOCK.search(text):
            raise SystemExit(f"{path} has no generated block")
        out[path] = render_blocks(text, path)
    return out


def stale() -> list[str]:
    """The generated files whose committed text differs from what the JSON renders to."""
    return [path for path, text in expected().items() if (REPO / path).read_text() != text]


def curve_figures() -> dict[str, Path]:
    """{summary file: its folder} for every summary whose learning curves the docs show."""
    return {
        SUMMARY: REPO / "results",
        **{f"results/{n}/summary.json": REPO / "results" / n for n in EXPERIMENTS},
    }


def figure_paths() -> list[Path]:
    """Every figure `draw_figures` writes (tests/experiments/test_docs.py: each one the docs show)."""
    paths = [REPO / "results" / "headline.png", REPO / "results" / "recipe.png"]
    for source, folder in curve_figures().items():
        paths += [folder / f"{task}_success_vs_step.png" for task in load(source)]  # plot_curves' names
    return paths


def draw_figures() -> list[Path]:
    """Every figure the docs show, from the committed JSON: the headline bars, the learning curves
    of the headline summary and of each experiment folder, the recipe sweep's curves."""
    from experiments.sweeps import recipe_sweep  # matplotlib and the sweep's variants: only here

    written = [res.plot_headline(load(SUMMARY), REPO / "results")]
    for source, folder in curve_figures().items():
        written += res.plot_curves(load(source), folder)
    recipe_png = REPO / "results" / "recipe.png"
    recipe_sweep.plot(load("results/recipe.json")["variants"], recipe_png)
    return [*written, recipe_png]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--check", action="store_true", help="write nothing; exit 1 if any file is out of date")
    p.add_argument("--no-plots", action="store_true", help="do not redraw the figures")
    a = p.parse_args(argv)
    if a.check:
        if out_of_date := stale():
            print(f"out of date (run `{COMMAND}`): {', '.join(out_of_date)}", file=sys.stderr)
            return 1
        print(f"{len(expected())} generated files match results/*.json")
        return 0
    for path, text in expected().items():
        if (REPO / path).read_text() != text:
            res.write_atomic(REPO / path, text)
            print(f"[docs] rewrote {path}")
    if not a.no_plots:
        for path in draw_figures():
            print(f"[docs] drew {path.relative_to(REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
