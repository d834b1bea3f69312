"""Turn `lerobot-eval` outputs into the paper-style results: JSON summary, Markdown table, plots.

Kept free of torch/mujoco so it runs anywhere; used by `examples/reproduce.py collect`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path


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


@dataclass(frozen=True)
class EvalPoint:
    """One `lerobot-eval` run of one checkpoint."""

    step: int
    n_episodes: int
    n_success: int
    eval_info: Path

    @property
    def pc_success(self) -> float:
        return 100.0 * self.n_success / self.n_episodes


def read_eval_info(path: Path, step: int) -> EvalPoint:
    """Parse an `eval_info.json` written by lerobot-eval 0.6 (`overall` block: pc_success, n_episodes)."""
    overall = json.loads(path.read_text())["overall"]
    n = int(overall["n_episodes"])
    return EvalPoint(
        step=step, n_episodes=n, n_success=round(overall["pc_success"] * n / 100), eval_info=path
    )


def summarise(points: list[EvalPoint], meta: dict) -> dict:
    """Best and final checkpoint of one training run, with the Wilson interval of each."""
    if not points:
        raise ValueError("no evaluated checkpoints to summarise")
    points = sorted(points, key=lambda p: p.step)
    final = points[-1]
    # Ties go to the earlier checkpoint: the paper reports the best of its periodic evaluations.
    best = max(points, key=lambda p: (p.pc_success, -p.step))
    return {
        "best": round(best.pc_success, 1),
        "best_step": best.step,
        "final": round(final.pc_success, 1),
        "final_step": final.step,
        "ci95_best": list(wilson_interval(best.n_success, best.n_episodes)),
        "ci95_final": list(wilson_interval(final.n_success, final.n_episodes)),
        "n_episodes": final.n_episodes,
        "curve": [[p.step, round(p.pc_success, 1)] for p in points],
        "eval_info": [str(p.eval_info) for p in points],
        **meta,
    }


# The paper's simulation numbers (best of 16 periodic evaluations), for side-by-side reading only.
PAPER_SIM: dict[str, dict[str, float]] = {
    "sort": {"act": 70, "row2": 74, "row3": 60, "row4": 80, "row5": 78, "row6": 82, "ghcbc": 96},
    "push_button": {"act": 66, "ghcbc": 76},
    "basketball": {"act": 18, "ghcbc": 100},
}
# Table 2's columns for each policy/row name used by examples/reproduce.py.
ROW_LAYOUT: dict[str, tuple[str, str, str]] = {
    "act": ("joint", "joint", "CVAE (LeRobot ACT)"),
    "row2": ("joint", "EE", "CVAE"),
    "row3": ("joint + EE", "EE", "CVAE"),
    "row4": ("GCBC", "EE", "CVAE"),
    "row5": ("GCBC", "EE", "none"),
    "row6": ("GCBC", "EE", "HCBC, actions"),
    "ghcbc": ("GCBC", "EE", "HCBC, actions + images"),
}


def rate_at(r: dict, step: int) -> float | None:
    """Success rate of the checkpoint saved at `step`, if that checkpoint was evaluated."""
    return next((rate for s, rate in r["curve"] if s == step), None)


def _fmt(rate: float | None) -> str:
    return "–" if rate is None else f"{rate:.0f}"


def markdown_table(summary: dict) -> str:
    """Markdown tables in the paper's layout.

    1. GHCBC vs ACT per task (the paper's headline comparison), best and final checkpoints.
    2. The sorting ablation (paper Table 2), with each row's pose input/output and latent, and
       every entry also read at the ablation's common step so rows trained for fewer steps are
       compared with ghcbc/act at equal training steps.
    3. The full listing, one line per task and policy/row.
    """
    out: list[str] = []
    head = [t for t in summary if {"ghcbc", "act"} <= summary[t].keys()]
    if head:
        out += [
            "| task | GHCBC best | ACT best | GHCBC final | ACT final | steps | paper GHCBC / ACT |",
            "|---|---|---|---|---|---|---|",
        ]
        for t in head:
            g, a = summary[t]["ghcbc"], summary[t]["act"]
            paper = PAPER_SIM.get(t, {})
            out.append(
                f"| {t} | {g['best']:.0f} | {a['best']:.0f} | {g['final']:.0f} | {a['final']:.0f} | "
                f"{g['train_steps']} / {a['train_steps']} | {_fmt(paper.get('ghcbc'))} / {_fmt(paper.get('act'))} |"
            )
        gap_best = sum(summary[t]["ghcbc"]["best"] - summary[t]["act"]["best"] for t in head) / len(head)
        gap_final = sum(summary[t]["ghcbc"]["final"] - summary[t]["act"]["final"] for t in head) / len(head)
        out += [
            "",
            f"Mean GHCBC − ACT over {len(head)} task(s): {gap_best:+.1f} points (best), "
            f"{gap_final:+.1f} points (final).",
            "",
        ]
    rows = summary.get("sort", {})
    ablation = [n for n in ROW_LAYOUT if n in rows and n.startswith("row")]
    if ablation:
        common = min(rows[n]["train_steps"] for n in ablation)
        out += [
            f"Sorting ablation (paper Table 2); 'at {common}' reads every entry at its step-{common} checkpoint.",
            "",
            f"| row | pose input | pose output | latent | best % | final % | at {common} % | steps | paper sim % |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for i, n in enumerate(ROW_LAYOUT, start=1):
            if n not in rows:
                continue
            r, (pin, pout, lat) = rows[n], ROW_LAYOUT[n]
            out.append(
                f"| {i} ({n}) | {pin} | {pout} | {lat} | {r['best']:.0f} | {r['final']:.0f} | "
                f"{_fmt(rate_at(r, common))} | {r['train_steps']} | {_fmt(PAPER_SIM['sort'].get(n))} |"
            )
        out.append("")
    out += [
        "| task | policy / row | best % (95% CI) | best step | final % (95% CI) | final step | episodes "
        "| steps | batch | demos |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for task, entries in summary.items():
        for name, r in entries.items():
            lo, hi = r["ci95_best"]
            flo, fhi = r["ci95_final"]
            out.append(
                f"| {task} | {name} | {r['best']:.0f} ({lo:.0f}–{hi:.0f}) | {r['best_step']} | "
                f"{r['final']:.0f} ({flo:.0f}–{fhi:.0f}) | {r['final_step']} | {r['n_episodes']} | {r['train_steps']} | "
                f"{r['batch_size']} | {r['n_demos']} |"
            )
    return "\n".join(out) + "\n"


def plot_curves(summary: dict, out_dir: Path) -> list[Path]:
    """Success rate vs training step, one PNG per task (like the paper's figure)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    for task, rows in summary.items():
        fig, ax = plt.subplots(figsize=(7, 3.6), dpi=120)
        for name, r in rows.items():
            steps, rates = zip(*r["curve"], strict=True)
            (line,) = ax.plot(steps, rates, marker="o", label=name)
            if (paper := PAPER_SIM.get(task, {}).get(name)) is not None:  # the paper's best, for scale
                ax.axhline(paper, ls=":", lw=1, color=line.get_color(), label=f"{name} (paper)")
        ax.set_title(f"{task}: success rate vs training step")
        ax.set_xlabel("training step")
        ax.set_ylabel("success (%)")
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
        # Legend outside the axes: the curves sit near 0 and 100, where a legend inside would hide them.
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        fig.tight_layout()
        path = out_dir / f"{task}_success_vs_step.png"
        fig.savefig(path)
        plt.close(fig)
        written.append(path)
    return written


def write_atomic(path: Path, text: str) -> None:
    """Write via a temporary sibling so an interrupted run never leaves a truncated result file."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)
