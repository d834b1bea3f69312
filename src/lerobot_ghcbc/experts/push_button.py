"""Button expert: close the gripper into a pusher, come down over the cap, press it past the threshold."""

import numpy as np

from lerobot_ghcbc.experts.base import (
    GRIPPER_CLOSED,
    Waypoint,
    WaypointExpert,
    hand_yaw,
    raised,
    top_down_quat,
)

FINGERTIP_BELOW_PINCH = 0.02  # m: closed fingertips reach 20 mm past the pinch point (sawyer.xml)
APPROACH_HEIGHT = 0.06  # m above the cap before the slow press
PRESS_DEPTH = 0.007  # m the fingertips go below the cap's resting top (success at 3 mm, travel 12 mm)


class PushButtonExpert(WaypointExpert):
    def waypoints(self, state: dict[str, np.ndarray], ee_pose: np.ndarray) -> list[Waypoint]:
        q = top_down_quat(hand_yaw(ee_pose[3:7]))  # the button is round: keep the hand's yaw
        touch = raised(state["button_pos"], FINGERTIP_BELOW_PINCH)
        return [
            Waypoint(raised(touch, APPROACH_HEIGHT), q, GRIPPER_CLOSED, max_speed=0.5),
            Waypoint(raised(touch, -PRESS_DEPTH), q, GRIPPER_CLOSED, max_speed=0.15, pause_s=0.3),
            Waypoint(raised(touch, APPROACH_HEIGHT), q, GRIPPER_CLOSED, max_speed=0.4),
        ]
