"""Scripted experts of the three Sawyer tasks: EE waypoints, minimum-jerk motion, the env's IK."""

from lerobot_ghcbc.constants import TASKS
from lerobot_ghcbc.experts.base import Waypoint, WaypointExpert
from lerobot_ghcbc.experts.basketball import BasketballExpert
from lerobot_ghcbc.experts.push_button import PushButtonExpert
from lerobot_ghcbc.experts.sort import SortExpert

EXPERTS: dict[str, type[WaypointExpert]] = {
    "sort": SortExpert,
    "push_button": PushButtonExpert,
    "basketball": BasketballExpert,
}


def make_expert(task: str) -> WaypointExpert:
    """A fresh expert for `task`; call `reset(env, obs)` after each `env.reset`."""
    if task not in EXPERTS:
        raise ValueError(f"Unknown task {task!r}; choose one of {', '.join(TASKS)}")
    return EXPERTS[task]()


__all__ = ["EXPERTS", "Waypoint", "WaypointExpert", "make_expert"]
