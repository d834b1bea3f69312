"""The statistics that decide a comparison: paired episodes (McNemar), several training seeds
(pooled Wilson interval, the spread of per-seed differences), checkpoint selection confirmed on
more episodes, and a plateau that can fail.

Hand-written because each is a few lines (exact binomial tails, one t quantile table) and the lab
should not pull a statistics package into the install for them.
"""

from __future__ import annotations

import json
import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from experiments.reproduce.results import EvalPoint, wilson_interval

# Two-sided 95 % quantiles of Student's t by degrees of freedom (1..10); beyond, 1.96 is close.
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228}
CONFIRM_TOP = 3  # checkpoints re-evaluated on more validation episodes before one is chosen
CONFIRM_EPISODES = 50


SUCCESS_ONLY = frozenset({"success"})


def episode_successes(
    eval_info: Path, first_seed: int | None = None, counted: frozenset[str] = SUCCESS_ONLY
) -> dict[int, bool]:
    """{seed: success} of one lerobot-eval run: from the env's per-episode outcomes stored in the
    file (each with its seed), else from LeRobot's success flags, episode i on `first_seed + i`.
    `counted`: the outcomes that count as a yes (e.g. every outcome that lifted the target, to pair
    two runs on the grasp); anything but success needs the stored outcomes."""
    info = json.loads(eval_info.read_text())
    episodes = (info.get("ghcbc_outcomes") or {}).get("episodes")
    if episodes:
        return {int(e["seed"]): e["outcome"] in counted for e in episodes}
    if counted != SUCCESS_ONLY:
        raise ValueError(f"{eval_info} has no per-episode outcomes: only success can be counted from it")
    flags = [bool(v) for t in info.get("per_task", []) for v in t.get("metrics", {}).get("successes", [])]
    if not flags or first_seed is None:
        raise ValueError(
            f"{eval_info} has no per-episode outcomes with seeds; pass first_seed (lerobot-eval's --seed)"
        )
    return {first_seed + i: v for i, v in enumerate(flags)}


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar p-value from the discordant counts (a succeeded where b failed, and
    the reverse): the binomial test of only_a out of only_a + only_b at 1/2."""
    n = only_a + only_b
    if n == 0:
        return 1.0
    k = min(only_a, only_b)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    return min(1.0, 2 * tail)


def p_stored(p: float) -> float:
    """A p-value as results/ keeps it: three significant digits, so a tiny one is not stored as 0."""
    return float(f"{p:.3g}")


@dataclass(frozen=True)
class Paired:
    """Two policies (or settings) on the same episodes' seeds."""

    n_episodes: int
    pc_a: float
    pc_b: float
    only_a: int
    only_b: int

    @property
    def p_value(self) -> float:
        return mcnemar_exact(self.only_a, self.only_b)


def paired(a: Path, b: Path, first_seed: int | None = None, counted: frozenset[str] = SUCCESS_ONLY) -> Paired:
    """McNemar's table of two evaluations on the same seeds (the seeds both ran); `first_seed`:
    lerobot-eval's --seed, for files without per-episode outcomes; `counted` as in
    `episode_successes`."""
    sa, sb = episode_successes(a, first_seed, counted), episode_successes(b, first_seed, counted)
    seeds = sorted(set(sa) & set(sb))
    if not seeds:
        raise ValueError(f"{a} and {b} share no episode seed: they cannot be paired")
    n = len(seeds)
    return Paired(
        n_episodes=n,
        pc_a=round(100 * sum(sa[s] for s in seeds) / n, 1),
        pc_b=round(100 * sum(sb[s] for s in seeds) / n, 1),
        only_a=sum(sa[s] and not sb[s] for s in seeds),
        only_b=sum(sb[s] and not sa[s] for s in seeds),
    )


def history_effect(encoder_z: Path, zero_z: Path) -> dict[str, object]:
    """summary.json's `history_effect`: GHCBC with the encoder's z against z = 0, paired by seed."""
    t = paired(encoder_z, zero_z)
    return {
        "pc_encoder_z": t.pc_a,
        "pc_zero_z": t.pc_b,
        "n_episodes": t.n_episodes,
        "discordant": [t.only_a, t.only_b],
        "p_value": p_stored(t.p_value),
        "test": "exact McNemar (two-sided) on the episodes' seeds",
    }


def pooled(points: Sequence[EvalPoint]) -> dict[str, object]:
    """Test episodes of several training seeds pooled: success and its Wilson interval."""
    n = sum(p.n_episodes for p in points)
    k = sum(p.n_success for p in points)
    if n == 0:
        raise ValueError("no episodes to pool")
    return {"pc_success": round(100 * k / n, 1), "ci95": list(wilson_interval(k, n)), "n_episodes": n}


def seed_difference(diffs: Sequence[float]) -> dict[str, object]:
    """Per-seed differences (points) of two policies: mean, a t interval over training seeds, and
    whether every seed agrees in sign. The interval counts seeds, not episodes: it is the test of
    a difference that would survive retraining."""
    if not diffs:
        raise ValueError("no per-seed differences")
    mean = statistics.fmean(diffs)
    out: dict[str, object] = {
        "per_seed": [round(d, 1) for d in diffs],
        "mean": round(mean, 1),
        "same_sign": all(d > 0 for d in diffs) or all(d < 0 for d in diffs),
        "n_seeds": len(diffs),
    }
    if len(diffs) >= 2:
        half = T975.get(len(diffs) - 1, 1.96) * statistics.stdev(diffs) / math.sqrt(len(diffs))
        out["ci95"] = [round(mean - half, 1), round(mean + half, 1)]
    return out


def confirm_candidates(points: Sequence[EvalPoint], top: int = CONFIRM_TOP) -> list[int]:
    """The steps to re-evaluate on more episodes: the `top` best by validation (ties: earlier)."""
    ranked = sorted(points, key=lambda p: (-p.pc_success, p.step))
    return sorted(p.step for p in ranked[:top])


def select_confirmed(points: Sequence[EvalPoint], confirmed: dict[int, EvalPoint]) -> EvalPoint:
    """The chosen checkpoint: the best of the confirmed ones on their larger evaluation (ties:
    earlier); without confirmations, the best by the first validation."""
    pool = list(confirmed.values()) or list(points)
    if not pool:
        raise ValueError("no evaluated checkpoints to select from")
    return max(pool, key=lambda p: (p.pc_success, -p.step))


def plateaued(points: Sequence[EvalPoint], chosen: EvalPoint) -> bool:
    """The curve has levelled off when the best of its last third of checkpoints lies inside the
    95 % interval of the chosen checkpoint (its larger, confirming evaluation). A curve still
    rising at its end, or one that peaked early and fell, fails this."""
    points = sorted(points, key=lambda p: p.step)
    if len(points) < 3:
        return False
    last = points[-max(1, len(points) // 3) :]
    lo, hi = chosen.ci95
    best_late = max(p.pc_success for p in last)
    return lo <= best_late <= hi
