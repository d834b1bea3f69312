"""Turn `lerobot-eval` outputs into the paper-style results: JSON summary, Markdown tables, plots.

Kept free of torch/mujoco so it runs anywhere; used by `python -m experiments.reproduce collect`.

Protocol (issue 12): every checkpoint is evaluated on validation seeds (100000..); the best one by
validation and the final one are then evaluated on separate test seeds (200000..). Headline numbers
are the test numbers; "best of validation" (the paper's protocol: best of checkpoints on the same
seeds it is scored on, so optimistic) is kept beside them, labelled.
"""

from __future__ import annotations

import datetime as dt
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

# The policies of the headline comparison, and the baselines GHCBC is compared against: LeRobot's
# ACT and row 1 inside the plugin (joint in/out, CVAE, GHCBC's backbone and normalisation).
HEADLINE = ("ghcbc", "act", "row1")
BASELINES = ("act", "row1")
PLATEAU_WINDOW = 3  # the last this many validation checkpoints must agree within their 95 % CIs
PLATEAU_TARGET = 95.0  # ... or the last one reaches this success rate (%)


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95% Wilson score interval for a binomial proportion, in percent.

    Hand-rolled (three lines) rather than pulling statsmodels into the install for one formula.
    """
    if n <= 0:
        raise ValueError(f"n must be > 0 to compute a confidence interval, got n={n}")
    p = successes / n
    denom = 1 + z**2 / n
    centre = (p + z**2 / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / denom
    return (round(100 * max(0.0, centre - half), 1), round(100 * min(1.0, centre + half), 1))


def seeds_label(seed: int | None, n: int) -> str | None:
    """lerobot-eval runs episode i on seed `seed + i`: "S..S+n-1"."""
    return None if seed is None else f"{seed}..{seed + n - 1}"


@dataclass(frozen=True)
class EvalPoint:
    """One `lerobot-eval` run of one checkpoint."""

    step: int
    n_episodes: int
    n_success: int
    eval_info: Path
    seed: int | None = None  # first evaluation seed
    failures: dict[str, int] = field(default_factory=dict, compare=False)
    # of the `timeout` failures, those holding the object over its goal (None: not recorded)
    timeout_over_goal: int | None = field(default=None, compare=False)

    @property
    def pc_success(self) -> float:
        return 100.0 * self.n_success / self.n_episodes

    @property
    def seeds(self) -> str | None:
        return seeds_label(self.seed, self.n_episodes)

    @property
    def ci95(self) -> list[float]:
        return list(wilson_interval(self.n_success, self.n_episodes))


def read_failures(eval_dir: Path, info: dict[str, Any] | None = None) -> dict[str, int]:
    """{failure category: episodes} of one evaluation; {} when the env did not report categories.

    Read from the counts `lerobot_ghcbc.evaluation.failures.attach_outcomes` stores in eval_info.json,
    else from the env's outcome log beside it; evaluations made before failure categories existed
    (or without the package) have neither and give {}.
    """
    if info is None:
        path = eval_dir / "eval_info.json"
        info = json.loads(path.read_text()) if path.exists() else {}
    stored = info.get("ghcbc_outcomes")
    if isinstance(stored, dict) and isinstance(stored.get("failures"), dict):
        return {str(k): int(v) for k, v in stored["failures"].items()}
    try:  # lazy: keeps this module importable without the package
        from lerobot_ghcbc.evaluation.failures import failure_counts
    except ImportError:
        return {}
    try:
        return failure_counts(eval_dir)
    except (FileNotFoundError, KeyError, ValueError):
        return {}


def read_eval_info(path: Path, step: int, seed: int | None = None) -> EvalPoint:
    """Parse an `eval_info.json` written by lerobot-eval 0.6 (`overall` block: pc_success, n_episodes)."""
    info = json.loads(path.read_text())
    overall = info["overall"]
    n = int(overall["n_episodes"])
    successes = [bool(s) for t in info.get("per_task", []) for s in t.get("metrics", {}).get("successes", [])]
    # Exact count from the per-episode flags when they are all there; else back from the percentage.
    n_success = sum(successes) if len(successes) == n else round(overall["pc_success"] * n / 100)
    return EvalPoint(
        step=step,
        n_episodes=n,
        n_success=n_success,
        eval_info=path,
        seed=seed,
        failures=read_failures(path.parent, info),
        timeout_over_goal=(info.get("ghcbc_outcomes") or {}).get("timeout_over_goal"),
    )


def select_best(points: list[EvalPoint]) -> EvalPoint:
    """Highest success; ties go to the earlier checkpoint (less training for the same result)."""
    if not points:
        raise ValueError("no evaluated checkpoints to select from")
    return max(points, key=lambda p: (p.pc_success, -p.step))


def is_plateau(points: list[EvalPoint], window: int = PLATEAU_WINDOW, target: float = PLATEAU_TARGET) -> bool:
    """True when the last `window` checkpoints' Wilson 95 % intervals share a common point (more
    training is not measurably changing success), or the last checkpoint is at >= `target` %."""
    points = sorted(points, key=lambda p: p.step)
    if not points:
        return False
    if points[-1].pc_success >= target:
        return True
    if len(points) < window:
        return False
    cis = [p.ci95 for p in points[-window:]]
    return max(lo for lo, _ in cis) <= min(hi for _, hi in cis)


def result_record(point: EvalPoint | None) -> dict[str, Any] | None:
    """The `test.best` / `test.final` record of one test-seed evaluation (None: not evaluated yet)."""
    if point is None:
        return None
    return {
        "step": point.step,
        "seeds": point.seeds,
        "n_episodes": point.n_episodes,
        "pc_success": round(point.pc_success, 1),
        "ci95": point.ci95,
        "failures": dict(point.failures),
        "timeout_over_goal": point.timeout_over_goal,
        "eval_info": str(point.eval_info),
    }


def summarise(
    points: list[EvalPoint],
    meta: dict[str, Any],
    tests: dict[int, EvalPoint] | None = None,
    prior: dict[int, EvalPoint] | None = None,
    final_step: int | None = None,
    hours_at_step: dict[int, float] | None = None,
    chosen: EvalPoint | None = None,
    plateau: bool | None = None,
) -> dict[str, Any]:
    """The summary.json entry of one training run.

    points: validation evaluations (one per checkpoint); tests / prior: test-seed evaluations by
    step (prior: z = 0 at inference); final_step: the run's last checkpoint (default: the last
    validated one); hours_at_step: cumulative training hours at each checkpoint; chosen / plateau:
    the selection confirmed on more validation episodes and its plateau test (stats.py), when the
    run has confirmations (default: the best of `points`, and `is_plateau`).
    `best`/`final`/`ci95_*` are the validation (paper-protocol) numbers, kept for old readers.
    """
    if not points:
        raise ValueError("no evaluated checkpoints to summarise")
    points = sorted(points, key=lambda p: p.step)
    final = points[-1]
    best = chosen or select_best(points)
    final_step = final.step if final_step is None else final_step
    tests = tests or {}
    hours_at_step = hours_at_step or {}
    entry: dict[str, Any] = {
        "best": round(best.pc_success, 1),
        "best_step": best.step,
        "final": round(final.pc_success, 1),
        "final_step": final.step,
        "ci95_best": best.ci95,
        "ci95_final": final.ci95,
        "n_episodes": final.n_episodes,
        "curve": [
            {
                "step": p.step,
                "pc_success": round(p.pc_success, 1),
                "n_episodes": p.n_episodes,
                "seeds": p.seeds,
                **({"train_hours": hours_at_step[p.step]} if p.step in hours_at_step else {}),
            }
            for p in points
        ],
        "selection": {
            "validation_seeds": seeds_label(points[0].seed, max(p.n_episodes for p in points)),
            "best_step": best.step,
        },
        "test": {"best": result_record(tests.get(best.step)), "final": result_record(tests.get(final_step))},
        "plateau": is_plateau(points) if plateau is None else plateau,
        "eval_info": [str(p.eval_info) for p in points],
    }
    if prior is not None:
        entry["test_latent_prior"] = {
            "best": result_record(prior.get(best.step)),
            "final": result_record(prior.get(final_step)),
        }
    # What explains the headline number: the failures of the test run of the selected checkpoint,
    # else (no test yet) of the last validation run.
    source = tests.get(best.step)
    label = f"test, step {best.step}"
    if source is None:
        source, label = final, f"validation, step {final.step}"
    entry["failures"] = dict(source.failures)
    entry["failures_from"] = label if source.failures else None
    entry["failures_n_episodes"] = source.n_episodes
    entry["failures_timeout_over_goal"] = source.timeout_over_goal
    return {**entry, **meta}


# ---------------------------------------------------------------------------------------- logs

# LeRobot's log format: "INFO 2026-12-14 19:45:20 ot_train.py:641 step:50 smpl:400 ...". The INFO
# lines can follow tqdm's progress bar on the same physical line (it ends in \r, not \n).
_LOG_LINE = re.compile(r"INFO (\d{4}-\d\d-\d\d \d\d:\d\d:\d\d) \S+ (.*)")
_SESSION_START = "Start offline training"
_CHECKPOINT = re.compile(r"Checkpoint policy after step (\d+)")


@dataclass
class TrainSession:
    """One `lerobot-train` process: its first and last logged step lines, and its checkpoints."""

    first: dt.datetime | None = None
    last: dt.datetime | None = None
    checkpoints: dict[int, dt.datetime] = field(default_factory=dict)

    @property
    def hours(self) -> float:
        return (
            0.0
            if self.first is None or self.last is None
            else (self.last - self.first).total_seconds() / 3600
        )


def parse_train_log(text: str) -> list[TrainSession]:
    """The training sessions in a log that `lerobot-train` runs appended to, one per process."""
    sessions: list[TrainSession] = []
    for raw in re.split(r"[\r\n]", text):
        m = _LOG_LINE.search(raw)
        if m is None:
            continue
        when, message = dt.datetime.fromisoformat(m.group(1)), m.group(2)
        if message.startswith(_SESSION_START) or not sessions:
            sessions.append(TrainSession())
            if message.startswith(_SESSION_START):
                continue
        cur = sessions[-1]
        if message.startswith("step:"):
            cur.first = cur.first or when
            cur.last = when
        elif ck := _CHECKPOINT.match(message):
            cur.checkpoints[int(ck.group(1))] = when
    return [s for s in sessions if s.first is not None or s.checkpoints]


def train_hours(logs: list[Path]) -> tuple[float | None, dict[int, float]]:
    """(total training hours, cumulative hours at each checkpoint step) over the logs' sessions.

    A session's time is from its first to its last logged step line (start-up, dataset loading and
    evaluation are excluded); sessions are summed, so time spent on steps that an interruption
    lost and a resume repeated is counted, as it was spent. None when no log has a step line.
    """
    sessions: list[TrainSession] = []
    for log in logs:
        if log.exists():
            sessions += parse_train_log(log.read_text(errors="replace"))
    sessions.sort(key=lambda s: s.first or min(s.checkpoints.values()))
    if not any(s.first for s in sessions):
        return None, {}
    done, at_step = 0.0, {}
    for s in sessions:
        for step, when in s.checkpoints.items():
            if s.first is None:
                at_step[step] = round(done, 4)
                continue
            # A checkpoint is written right after its step's line, maybe past the session's last one.
            when = min(max(when, s.first), s.last or when)
            at_step[step] = round(done + (when - s.first).total_seconds() / 3600, 4)
        done += s.hours
    return round(done, 4), at_step


# -------------------------------------------------------------------------------------- tables

# The paper's simulation numbers (best of 16 periodic evaluations), for side-by-side reading only.
# Its row 1 is ACT, so `row1` (our in-plugin row 1) is read against the paper's ACT.
PAPER_SIM: dict[str, dict[str, float]] = {
    "sort": {"act": 70, "row2": 74, "row3": 60, "row4": 80, "row5": 78, "row6": 82, "ghcbc": 96},
    "push_button": {"act": 66, "ghcbc": 76},
    "basketball": {"act": 18, "ghcbc": 100},
}
# Table 2's columns for each policy/row name used by experiments.reproduce.
ROW_LAYOUT: dict[str, tuple[str, str, str]] = {
    "act": ("joint", "joint", "CVAE (LeRobot ACT)"),
    "row1": ("joint", "joint", "CVAE (plugin, GHCBC backbone)"),
    "row2": ("joint", "EE", "CVAE"),
    "row3": ("joint + EE", "EE", "CVAE"),
    "row4": ("GCBC", "EE", "CVAE"),
    "row5": ("GCBC", "EE", "none"),
    "row6": ("GCBC", "EE", "HCBC, actions"),
    "ghcbc": ("GCBC", "EE", "HCBC, actions + images"),
}
LABELS = {"ghcbc": "GHCBC", "act": "ACT", "row1": "row 1"}


def paper_number(task: str, name: str) -> float | None:
    return PAPER_SIM.get(task, {}).get("act" if name == "row1" else name)


def curve_points(r: dict[str, Any]) -> list[tuple[int, float, float | None]]:
    """(step, success %, train hours or None) of an entry's curve; reads the old [[step, %]] form too."""
    out = []
    for c in r.get("curve", []):
        if isinstance(c, dict):
            out.append((int(c["step"]), float(c["pc_success"]), c.get("train_hours")))
        else:
            out.append((int(c[0]), float(c[1]), None))
    return out


def rate_at(r: dict[str, Any], step: int) -> float | None:
    """Validation success of the checkpoint saved at `step`, if that checkpoint was evaluated."""
    return next((rate for s, rate, _ in curve_points(r) if s == step), None)


def result_of(r: dict[str, Any] | None, which: str = "best", key: str = "test") -> dict[str, Any] | None:
    """`r[key][which]` (a test result) or None for entries without it (old or not tested yet)."""
    return ((r or {}).get(key) or {}).get(which)


def _fmt(rate: float | None) -> str:
    return "–" if rate is None else f"{rate:.0f}"


def _pct(t: dict[str, Any] | None, ci: bool = True) -> str:
    if not t:
        return "n/a"
    lo, hi = t["ci95"]
    return f"{t['pc_success']:.0f} ({lo:.0f}–{hi:.0f})" if ci else f"{t['pc_success']:.0f}"


def stronger_baseline(entries: dict[str, Any], which: str = "best") -> str | None:
    """The baseline (act or row1) with the higher test success on this task; None if neither is tested."""
    tested = [
        (result_of(entries.get(b), which)["pc_success"], b)
        for b in BASELINES
        if result_of(entries.get(b), which)
    ]
    return max(tested, key=lambda x: (x[0], x[1] == "act"))[1] if tested else None


def _at(t: dict[str, Any] | None) -> str:
    return f" @{t['step']}" if t else ""


def _failures(f: dict[str, int] | None, n: int | None, over_goal: int | None = None) -> str:
    """Most frequent first, with the share of all episodes ("wrong_box 30 (60 %)"); a timeout count
    also says how many held the object over the goal ("timeout 12 (24 %, 9 over the goal)")."""

    def share(k: str, v: int) -> str:
        parts = [f"{100 * v / n:.0f} %"] if n else []
        parts += [f"{over_goal} over the goal"] if k == "timeout" and over_goal is not None else []
        return f" ({', '.join(parts)})" if parts else ""

    shown = [f"{k} {v}{share(k, v)}" for k, v in sorted((f or {}).items(), key=lambda kv: -kv[1]) if v]
    return ", ".join(shown) if shown else "–"


def blind_floor_of(summary: dict[str, Any], task: str) -> dict[str, Any] | None:
    return next((r["blind_floor"] for r in summary.get(task, {}).values() if r.get("blind_floor")), None)


def markdown_table(summary: dict[str, Any]) -> str:
    """results/table.md: every table below, in this order. The README's headline table and
    docs/results.md's tables are the same functions' output (`python -m experiments.docs`).

    1. Headline: GHCBC vs ACT and row 1 per task on the test seeds (checkpoint chosen on validation
       seeds), the gap to the stronger baseline, the final checkpoint, z = 0, the blind floor, and
       the paper's protocol (best of the validation evaluations) beside, labelled.
    2. The sorting ablation (paper Table 2), test numbers, plus validation read at a common step.
    3. Failure categories behind each test number.
    4. The full listing, one line per task and policy/row.
    """
    parts = (headline_table, ablation_table, failures_table, listing_table)
    return "".join(part(summary) for part in parts)


def _lines(out: list[str]) -> str:
    return "".join(f"{line}\n" for line in out)


def headline_table(summary: dict[str, Any]) -> str:
    """GHCBC against ACT and row 1 per task (test seeds), with the mean gaps below; "" without both."""
    out: list[str] = []
    head = [t for t in summary if "ghcbc" in summary[t] and any(b in summary[t] for b in BASELINES)]
    if head:
        out += [
            "Test seeds (checkpoint chosen on validation seeds); % (95 % Wilson CI). 'paper protocol' is the best "
            "validation evaluation of all checkpoints (optimistic: chosen and scored on the same seeds).",
            "",
            "| task | GHCBC | ACT | row 1 | GHCBC − stronger | GHCBC final | ACT final | row 1 final | GHCBC z=0 "
            "| blind floor | steps | paper protocol GHCBC / ACT / row 1 | paper GHCBC / ACT |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        gaps: dict[str, list[float]] = {"best": [], "final": []}
        for t in head:
            e = summary[t]
            g = e["ghcbc"]
            cells = {}
            for which in ("best", "final"):
                b = stronger_baseline(e, which)
                gt = result_of(g, which)
                if b and gt:
                    gap = gt["pc_success"] - result_of(e[b], which)["pc_success"]
                    gaps[which].append(gap)
                    cells[which] = f"{gap:+.0f} (vs {LABELS[b]})"
                else:
                    cells[which] = "n/a"
            floor = blind_floor_of(summary, t)
            steps = " / ".join(str(e[n].get("train_steps")) for n in HEADLINE if n in e)
            paper_protocol = " / ".join(_fmt(e[n]["best"]) if n in e else "–" for n in HEADLINE)
            out.append(
                f"| {t} | {_pct(result_of(g))} | {_pct(result_of(e.get('act')))} | {_pct(result_of(e.get('row1')))} | "
                f"{cells['best']} | {_pct(result_of(g, 'final'), ci=False)} | "
                f"{_pct(result_of(e.get('act'), 'final'), ci=False)} | {_pct(result_of(e.get('row1'), 'final'), ci=False)} | "
                f"{_pct(result_of(g, key='test_latent_prior'), ci=False)} | {_pct(floor, ci=False)} | {steps} | "
                f"{paper_protocol} | {_fmt(paper_number(t, 'ghcbc'))} / {_fmt(paper_number(t, 'act'))} |"
            )
        out.append("")
        for which, label in (("best", "best-by-validation checkpoint"), ("final", "final checkpoint")):
            if gaps[which]:
                out.append(
                    f"Mean GHCBC − stronger baseline over {len(gaps[which])} task(s), {label}, test seeds: "
                    f"{sum(gaps[which]) / len(gaps[which]):+.1f} points."
                )
            else:
                out.append(f"Mean GHCBC − stronger baseline, {label}: n/a (no test results yet).")
        out.append("")
    return _lines(out)


def ablation_table(summary: dict[str, Any]) -> str:
    """The sorting ablation (paper Table 2) on the test seeds; "" without ablation rows."""
    out: list[str] = []
    rows = summary.get("sort", {})
    ablation = [n for n in ROW_LAYOUT if n in rows and n.startswith("row") and n != "row1"]
    if ablation:
        common = min(rows[n]["train_steps"] or 0 for n in ablation)
        out += [
            f"Sorting ablation (paper Table 2), test seeds; 'val at {common}' reads every validation curve at "
            f"step {common}.",
            "",
            f"| row | pose input | pose output | latent | test % (95% CI) | test step | val best % | val at {common} % "
            "| steps | paper sim % |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        for i, n in enumerate(ROW_LAYOUT):
            if n not in rows:
                continue
            r, (pin, pout, lat) = rows[n], ROW_LAYOUT[n]
            t = result_of(r)
            number = 1 if i <= 1 else i  # act and row1 are both row 1
            out.append(
                f"| {number} ({n}) | {pin} | {pout} | {lat} | {_pct(t)} | {t['step'] if t else 'n/a'} | "
                f"{_fmt(r['best'])} | {_fmt(rate_at(r, common))} | {r['train_steps']} | "
                f"{_fmt(paper_number('sort', n))} |"
            )
        out.append("")
    return _lines(out)


def failures_table(summary: dict[str, Any]) -> str:
    """Failure categories behind each reported number, and the blind floor's."""
    out: list[str] = []
    failing = [(t, n, r) for t, es in summary.items() for n, r in es.items() if r.get("failures_from")]
    floors = [(t, blind_floor_of(summary, t)) for t in summary if blind_floor_of(summary, t)]
    if failing or floors:
        out += [
            "Failure categories (episodes) behind each number.",
            "",
            "| task | policy | evaluation | failures |",
        ]
        out.append("|---|---|---|---|")
        out += [
            f"| {t} | {n} | {r['failures_from']} | "
            f"{_failures(r['failures'], r.get('failures_n_episodes'), r.get('failures_timeout_over_goal'))} |"
            for t, n, r in failing
        ]
        out += [
            f"| {t} | blind floor | {f['n_episodes']} ep. from seed {f.get('seed')} | {_failures(f.get('failures'), f['n_episodes'])} |"
            for t, f in floors
        ]
        out.append("")
    return _lines(out)


def listing_table(summary: dict[str, Any]) -> str:
    """One line per task and policy/row: test, validation, plateau, training hours, setup."""
    out = [
        "| task | policy / row | test best % (95% CI) | test final % (95% CI) | val best % (95% CI) | best step "
        "| val final % | final step | val episodes | plateau | train h | steps | batch | demos | image | backbone |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for task, entries in summary.items():
        for name, r in entries.items():
            lo, hi = r["ci95_best"]
            tb, tf = result_of(r), result_of(r, "final")
            hours = r.get("train_hours")
            image = "x".join(str(s) for s in r["image_shape"][-2:]) if r.get("image_shape") else "n/a"
            plateau = "n/a" if "plateau" not in r else ("yes" if r["plateau"] else "no")
            out.append(
                f"| {task} | {name} | {_pct(tb)}{_at(tb)} | {_pct(tf)}{_at(tf)} | {r['best']:.0f} ({lo:.0f}–{hi:.0f}) | {r['best_step']} | "
                f"{r['final']:.0f} | {r['final_step']} | {r['n_episodes']} | {plateau} | "
                f"{'n/a' if hours is None else f'{hours:.2f}'} | {r['train_steps']} | {r['batch_size']} | "
                f"{r['n_demos']} | {image} | {r.get('backbone') or 'n/a'} |"
            )
    return _lines(out)


# --------------------------------------------------------------------------------------- plots


def plot_curves(summary: dict[str, Any], out_dir: Path) -> list[Path]:
    """Per task, one PNG: validation success vs training step (left) and vs training hours (right)
    for GHCBC, ACT and row 1 (sort: the ablation rows too, thin), with the test results of the
    selected (star) and final (diamond) checkpoints, the blind floor (grey dashes) and the paper's
    numbers (dotted, in each policy's colour)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for task, rows in summary.items():
        fig, (ax_s, ax_h) = plt.subplots(1, 2, figsize=(11, 3.8), dpi=120, sharey=True)
        names = [n for n in HEADLINE if n in rows] + [n for n in rows if n not in HEADLINE]
        has_hours = False
        for name in names:
            r = rows[name]
            pts = curve_points(r)
            if not pts:
                continue
            main = name in HEADLINE
            style = {
                "marker": "o",
                "ms": 4 if main else 2,
                "lw": 1.6 if main else 0.8,
                "alpha": 1 if main else 0.6,
            }
            steps, rates, hours = zip(*pts, strict=True)
            (line,) = ax_s.plot(steps, rates, label=f"{LABELS.get(name, name)} (val)", **style)
            colour = line.get_color()
            timed = [(h, rate) for h, rate in zip(hours, rates, strict=True) if h is not None]
            if timed:
                has_hours = True
                ax_h.plot(*zip(*timed, strict=True), color=colour, **style)
            at_hours = {s: h for s, _, h in pts if h is not None}
            for which, marker in (("best", "*"), ("final", "D")):
                t = result_of(r, which)
                if t is None:
                    continue
                kw = {"marker": marker, "color": colour, "ms": 11 if marker == "*" else 6, "ls": "none"}
                lo, hi = t["ci95"]
                err = [[t["pc_success"] - lo], [hi - t["pc_success"]]]
                ax_s.errorbar([t["step"]], [t["pc_success"]], yerr=err, mec="k", mew=0.6, **kw)
                if t["step"] in at_hours:
                    ax_h.errorbar([at_hours[t["step"]]], [t["pc_success"]], yerr=err, mec="k", mew=0.6, **kw)
            if main and (paper := paper_number(task, name)) is not None and name != "row1":
                for ax in (ax_s, ax_h):
                    ax.axhline(paper, ls=":", lw=1, color=colour)
                ax_s.plot(
                    [],
                    [],
                    ls=":",
                    color=colour,
                    label=f"{LABELS.get(name, name)} (paper{', = row 1' if name == 'act' else ''})",
                )
        if (floor := blind_floor_of(summary, task)) is not None:
            for ax in (ax_s, ax_h):
                ax.axhline(floor["pc_success"], ls="--", lw=1.2, color="0.45")
            ax_s.plot([], [], ls="--", color="0.45", label=f"blind floor ({floor['pc_success']:.0f} %)")
        ax_s.plot([], [], "k*", ls="none", label="test: best-by-val ckpt")
        ax_s.plot([], [], "kD", ls="none", ms=5, label="test: final ckpt")
        ax_s.set_title(f"{task}: success vs training step")
        ax_s.set_xlabel("training step")
        ax_s.set_ylabel("success (%)")
        ax_h.set_title(f"{task}: success vs training hours")
        ax_h.set_xlabel("training hours (wall clock, summed over sessions)")
        if not has_hours:
            ax_h.text(0.5, 0.5, "no training logs with timestamps", ha="center", transform=ax_h.transAxes)
        for ax in (ax_s, ax_h):
            ax.set_ylim(-3, 103)
            ax.grid(alpha=0.3)
        # Legend outside the axes: the curves sit near 0 and 100, where a legend inside would hide them.
        ax_h.legend(
            *ax_s.get_legend_handles_labels(), fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0)
        )
        fig.tight_layout()
        path = out_dir / f"{task}_success_vs_step.png"
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written


def plot_headline(summary: dict[str, Any], out_dir: Path) -> Path:
    """results/headline.png: the headline table as bars, per task GHCBC, ACT and row 1 on the test
    seeds (checkpoint chosen on validation) with 95 % Wilson intervals, the final checkpoints as
    diamonds, the blind floor (grey dashes) and the paper's GHCBC / ACT (dotted)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = [t for t in summary if "ghcbc" in summary[t]]
    fig, ax = plt.subplots(figsize=(8, 3.6), dpi=120)
    width = 0.26
    colours = {"ghcbc": "C0", "act": "C1", "row1": "C2"}
    for i, name in enumerate(HEADLINE):
        for x, task in enumerate(tasks):
            best, final = result_of(summary[task].get(name)), result_of(summary[task].get(name), "final")
            if not best:
                continue
            pos = x + (i - 1) * width
            lo, hi = best["ci95"]
            ax.bar(
                pos,
                best["pc_success"],
                width * 0.9,
                color=colours[name],
                label=LABELS[name] if x == 0 else None,
            )
            ax.errorbar(pos, best["pc_success"], yerr=[[best["pc_success"] - lo], [hi - best["pc_success"]]],
                        color="k", lw=1, capsize=3)  # fmt: skip
            if final:
                ax.plot(pos, final["pc_success"], "D", color="w", mec="k", ms=5,
                        label="final checkpoint" if x == 0 and i == 0 else None)  # fmt: skip
    for x, task in enumerate(tasks):
        if (floor := blind_floor_of(summary, task)) is not None:
            ax.hlines(floor["pc_success"], x - 0.45, x + 0.45, colors="0.4", linestyles="--",
                      label="blind floor" if x == 0 else None, zorder=3)  # fmt: skip
        for name, ls in (("ghcbc", ":"), ("act", "-.")):
            if (paper := paper_number(task, name)) is not None:
                ax.hlines(paper, x - 0.45, x + 0.45, colors=colours[name], linestyles=ls, lw=1.2,
                          label=f"paper {LABELS[name]}" if x == 0 else None, zorder=3)  # fmt: skip
    ax.set_xticks(range(len(tasks)), tasks)
    ax.set_ylabel("test success (%)")
    ax.set_ylim(0, 105)
    ax.set_title("Test seeds, checkpoint chosen on validation seeds (95 % Wilson intervals)", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    path = out_dir / "headline.png"
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path


def write_atomic(path: Path, text: str) -> None:
    """Write via a temporary sibling so an interrupted run never leaves a truncated result file."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


# Where absolute machine paths start; none may appear in a file under results/ (a test checks).
ABSOLUTE_PATH = re.compile(r"(?<![\w.~-])/(?:work|root|home|tmp|Users|mnt)/[^\s\"',]*")


def repo_relative(value: Any, repo: Path) -> Any:
    """`value` (a path, a string, or JSON-like data) with every absolute path under `repo` made
    repo-relative: "/abs/repo/outputs/x.mp4" -> "outputs/x.mp4", "/abs/repo" -> ".". Anything else,
    numbers included, is returned unchanged."""
    if isinstance(value, dict):
        return {k: repo_relative(v, repo) for k, v in value.items()}
    if isinstance(value, list):
        return [repo_relative(v, repo) for v in value]
    if isinstance(value, Path):
        value = str(value)
    if not isinstance(value, str):
        return value
    root = str(repo).rstrip("/")
    return "." if value == root else value.replace(f"{root}/", "")


def repo_relative_text(text: str, repo: Path) -> str:
    """A JSON or Markdown file's text with the absolute paths under `repo` made repo-relative, every
    other byte unchanged (so numbers keep their exact spelling)."""
    root = str(repo).rstrip("/")
    return text.replace(f"{root}/", "").replace(f'"{root}"', '"."')
