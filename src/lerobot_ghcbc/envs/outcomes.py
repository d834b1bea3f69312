"""How an episode ended: ``success`` or one failure category per task, read from the simulator's state.

The env tracks events from privileged state after every control step (which objects the fingers
held and lifted, where a held object was let go, how far the button travelled) and, when the
episode ends, reports ``info["outcome"]``: ``SUCCESS`` or one of ``FAILURE_CATEGORIES[task]``.
The categories of a task are mutually exclusive; the first that applies, in the order below, wins.
Defined here without MuJoCo, so analysers can read them without the ``sim`` extra.
"""

from __future__ import annotations

SUCCESS = "success"
# File name of an evaluation's outcome log (one JSON line per episode), beside lerobot-eval's eval_info.json.
OUTCOMES_FILE = "outcomes.jsonl"

FAILURE_CATEGORIES: dict[str, tuple[str, ...]] = {
    "sort": ("wrong_box", "timeout", "missed_box", "dropped", "grasped_distractor", "no_grasp"),
    "push_button": ("timeout", "weak_press", "missed_cap", "no_press"),
    "basketball": ("timeout", "missed_hoop", "dropped", "no_grasp"),
}

# What each category means (docs/env.md has the thresholds).
FAILURE_DESCRIPTIONS: dict[str, str] = {
    "no_grasp": "never lifted the object (or any object)",
    "grasped_distractor": "lifted a distractor block, never the target",
    "dropped": "lifted the target, then let it go away from the goal",
    "missed_box": "let the target go over or next to the target box, but it ended outside",
    "wrong_box": "put the target block in the other box",
    "missed_hoop": "let the ball go over or next to the hoop, but it did not go in",
    "no_press": "never touched the button",
    "missed_cap": "pressed the button's housing, never its cap",
    "weak_press": "touched the cap but never pressed it the 3 mm that count",
    "timeout": "still holding the object (pressing the cap) when the time ran out",
}

__all__ = ["FAILURE_CATEGORIES", "FAILURE_DESCRIPTIONS", "OUTCOMES_FILE", "SUCCESS"]
