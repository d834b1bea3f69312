"""Scripted experts of the three Sawyer tasks: EE waypoints, minimum-jerk motion, the env's IK."""

import inspect

from lerobot_ghcbc.experts.base import Waypoint, WaypointExpert
from lerobot_ghcbc.experts.basketball import BasketballExpert
from lerobot_ghcbc.experts.push_button import PushButtonExpert
from lerobot_ghcbc.experts.sort import SortExpert
from lerobot_ghcbc.world import TASKS, check_choice

EXPERTS: dict[str, type[WaypointExpert]] = {
    "sort": SortExpert,
    "push_button": PushButtonExpert,
    "basketball": BasketballExpert,
}


def make_expert(task: str, **options: float) -> WaypointExpert:
    """A fresh expert for `task`; call `reset(env, obs)` after each `env.reset`.

    `options` are the expert's constructor arguments (sort: `carry_height`).
    """
    cls = EXPERTS[check_choice("task", task, TASKS)]
    if unknown := sorted(set(options) - set(inspect.signature(cls).parameters)):
        known = sorted(inspect.signature(cls).parameters) or "none"
        raise ValueError(f"the {task} expert has no option {unknown}; its options: {known}")
    return cls(**options)


__all__ = ["EXPERTS", "Waypoint", "WaypointExpert", "make_expert"]
