"""Scripted experts of the three Sawyer tasks: EE waypoints, minimum-jerk motion, the env's IK."""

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


def make_expert(task: str) -> WaypointExpert:
    """A fresh expert for `task`; call `reset(env, obs)` after each `env.reset`."""
    return EXPERTS[check_choice("task", task, TASKS)]()


__all__ = ["EXPERTS", "Waypoint", "WaypointExpert", "make_expert"]
