"""Failure categories of a ``lerobot-eval`` run, read beside its ``eval_info.json``.

``lerobot-eval`` keeps only success per episode, so the env writes each episode's outcome to
``<output_dir>/outcomes.jsonl`` (``--env.outcome_log``, on by default under ``lerobot-eval
--output_dir=...``). This module matches those lines to the evaluated episodes and counts them:

    failure_counts("outputs/eval/ghcbc_push_button")  # {"timeout": 0, "weak_press": 3, ...}

``attach_outcomes(eval_dir)`` also stores the episodes and counts in ``eval_info.json`` under
``"ghcbc_outcomes"``, so a copy of that one file carries them (``failure_counts(eval_info_dict)``),
with ``timeout_over_goal``: how many timeouts ended holding the object over its goal.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path
from typing import Any

from lerobot_ghcbc.envs.outcomes import FAILURE_CATEGORIES, OUTCOMES_FILE, SUCCESS

EVAL_INFO = "eval_info.json"
OUTCOMES_KEY = "ghcbc_outcomes"
EPISODE_KEYS = ("seed", "outcome", "steps", "held_over_goal")  # per episode; the other keys are conditions


def read_outcomes(eval_dir: str | Path) -> list[dict[str, Any]]:
    """The outcome records of the episodes ``eval_info.json`` counts, in its episode order.

    lerobot-eval seeds episode i with ``--seed + i`` and, when ``--eval.n_episodes`` is not a multiple
    of ``--eval.batch_size``, runs a few extra episodes that it drops: the records are sorted by seed
    and cut to its ``n_episodes``. Raises ``ValueError`` if their successes disagree with eval_info's.
    """
    eval_dir = Path(eval_dir)
    log = eval_dir / OUTCOMES_FILE
    if not log.exists():
        raise FileNotFoundError(
            f"{log} not found: evaluate with lerobot-eval --output_dir={eval_dir} (the env writes it there "
            "by default) or pass --env.outcome_log=PATH"
        )
    records = [json.loads(line) for line in log.read_text().splitlines() if line.strip()]
    if all(r.get("seed") is not None for r in records):
        records.sort(key=lambda r: r["seed"])
    info_path = eval_dir / EVAL_INFO
    if not info_path.exists():
        return records
    info = json.loads(info_path.read_text())
    records = records[: info["overall"]["n_episodes"]]
    successes = [bool(s) for task in info.get("per_task", []) for s in task["metrics"]["successes"]]
    if successes and successes != [r["outcome"] == SUCCESS for r in records]:
        raise ValueError(
            f"{log} does not match {info_path}: {sum(successes)} successes in eval_info, "
            f"{sum(r['outcome'] == SUCCESS for r in records)} in the outcome log (from another run?)"
        )
    return records


def count(records: list[dict[str, Any]]) -> dict[str, int]:
    """Failure counts: every category of the records' task (0 if absent), then any other non-success."""
    tasks = {r["task"] for r in records}
    counts = Counter(r["outcome"] for r in records if r["outcome"] != SUCCESS)
    categories = [c for task in sorted(tasks) for c in FAILURE_CATEGORIES.get(task, ())]
    return {c: counts.get(c, 0) for c in dict.fromkeys([*categories, *sorted(counts)])}


def timeouts_over_goal(records: list[dict[str, Any]]) -> int | None:
    """Timeouts that ended holding the object over its goal (never let go); None when the records
    do not say (push_button, or logs written before ``held_over_goal`` was recorded)."""
    if not records or any(r.get("held_over_goal") is None for r in records):
        return None
    return sum(r["outcome"] == "timeout" and bool(r["held_over_goal"]) for r in records)


def failure_counts(source: str | Path | dict[str, Any]) -> dict[str, int]:
    """``{category: episodes}`` of an evaluation: an eval output dir, its ``eval_info.json`` path, or an
    eval_info dict that went through :func:`attach_outcomes`. Successes are not counted."""
    if isinstance(source, dict):
        if OUTCOMES_KEY not in source:
            raise KeyError(
                f"this eval_info has no {OUTCOMES_KEY!r}: pass its directory, or run attach_outcomes() on it"
            )
        return dict(source[OUTCOMES_KEY]["failures"])
    path = Path(source)
    return count(read_outcomes(path.parent if path.name == EVAL_INFO else path))


def attach_outcomes(eval_dir: str | Path) -> dict[str, Any]:
    """Store the episodes' outcomes and failure counts in ``<eval_dir>/eval_info.json``; returns that info."""
    eval_dir = Path(eval_dir)
    records = read_outcomes(eval_dir)
    info_path = eval_dir / EVAL_INFO
    info = json.loads(info_path.read_text())
    info[OUTCOMES_KEY] = {
        "failures": count(records),
        "timeout_over_goal": timeouts_over_goal(records),
        "episodes": [{k: r[k] for k in EPISODE_KEYS if k in r} for r in records],
        "conditions": {k: v for k, v in records[0].items() if k not in EPISODE_KEYS} if records else {},
    }
    info_path.write_text(json.dumps(info, indent=2))
    return info


__all__ = [
    "OUTCOMES_KEY",
    "attach_outcomes",
    "count",
    "failure_counts",
    "read_outcomes",
    "timeouts_over_goal",
]
