"""Failure counts from an outcome log matched to lerobot-eval's eval_info.json, without the simulator."""

from __future__ import annotations

import json
from pathlib import Path

from lerobot_ghcbc.evaluation.failures import attach_outcomes, failure_counts


def write_eval(tmp_path: Path, records: list[dict]) -> Path:
    successes = [r["outcome"] == "success" for r in records]
    info = {
        "overall": {"n_episodes": len(records), "pc_success": 100 * sum(successes) / len(records)},
        "per_task": [{"metrics": {"successes": successes}}],
    }
    (tmp_path / "eval_info.json").write_text(json.dumps(info))
    # Written out of seed order, as async workers do.
    (tmp_path / "outcomes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in reversed(records)))
    return tmp_path


def record(seed: int, outcome: str, over: bool | str | None = False, **extra) -> dict:
    """One outcome line; over="absent" leaves held_over_goal out (a log from before it was recorded)."""
    held = {} if over == "absent" else {"held_over_goal": over}
    return {
        "seed": seed,
        "task": "sort",
        "outcome": outcome,
        "steps": 240,
        **held,
        "lighting": "default",
        **extra,
    }


def test_timeouts_over_the_goal_are_counted_beside_the_categories(tmp_path: Path) -> None:
    records = [
        record(0, "timeout", True),
        record(1, "timeout", False),
        record(2, "timeout", True),
        record(3, "success", False),
        record(4, "no_grasp", False),
    ]
    info = attach_outcomes(write_eval(tmp_path, records))["ghcbc_outcomes"]
    assert info["failures"]["timeout"] == 3 and info["failures"]["no_grasp"] == 1
    assert info["timeout_over_goal"] == 2
    assert info["episodes"][0] == {"seed": 0, "outcome": "timeout", "steps": 240, "held_over_goal": True}
    assert info["conditions"] == {"task": "sort", "lighting": "default"}  # not a per-episode key
    assert failure_counts(info | {"ghcbc_outcomes": info}) == info["failures"]


def test_logs_without_the_field_give_no_count(tmp_path: Path) -> None:
    records = [record(0, "timeout", "absent"), record(1, "no_grasp", "absent")]
    info = attach_outcomes(write_eval(tmp_path, records))["ghcbc_outcomes"]
    assert info["timeout_over_goal"] is None
    assert info["episodes"][0] == {"seed": 0, "outcome": "timeout", "steps": 240}
