"""Basketball expert: top-down grasp of the ball, lift above the backboard, move over the rim, drop."""

import numpy as np

from lerobot_ghcbc.experts.base import (
    GRIPPER_CLOSED,
    GRIPPER_OPEN,
    Waypoint,
    WaypointExpert,
    hand_yaw,
    raised,
    top_down_quat,
)

GRASP_ABOVE_CENTRE = 0.004  # m: pinch point just above the ball centre, fingertips clear of the table
APPROACH_HEIGHT = 0.06  # m above the grasp where the slow final descent starts
CARRY_ABOVE_RIM = 0.17  # m: the ball and the hand pass over the backboard (its top is 0.12 m above the rim)
RELEASE_ABOVE_RIM = 0.06  # m, ball centre above the rim plane at release


class BasketballExpert(WaypointExpert):
    def waypoints(self, state: dict[str, np.ndarray], ee_pose: np.ndarray) -> list[Waypoint]:
        q = top_down_quat(hand_yaw(ee_pose[3:7]))  # the ball is round: keep the hand's yaw
        grasp = raised(state["ball_pos"], GRASP_ABOVE_CENTRE)
        rim = state["hoop_rim_pos"]
        carry = np.r_[rim[:2], rim[2] + CARRY_ABOVE_RIM]
        release = np.r_[rim[:2], rim[2] + RELEASE_ABOVE_RIM]
        # The home pose hovers near the hoop: first go over the ball at carry height, then straight down.
        return [
            Waypoint(np.r_[grasp[:2], max(carry[2], ee_pose[2])], q, GRIPPER_OPEN, max_speed=0.5),
            Waypoint(raised(grasp, APPROACH_HEIGHT), q, GRIPPER_OPEN, max_speed=0.5),
            Waypoint(grasp, q, GRIPPER_OPEN, max_speed=0.25, pause_s=0.1),
            Waypoint(grasp, q, GRIPPER_CLOSED, pause_s=0.35),
            Waypoint(np.r_[grasp[:2], carry[2]], q, GRIPPER_CLOSED, max_speed=0.5),
            Waypoint(carry, q, GRIPPER_CLOSED, max_speed=0.5),
            Waypoint(release, q, GRIPPER_CLOSED, max_speed=0.3, pause_s=0.1),
            Waypoint(release, q, GRIPPER_OPEN, pause_s=0.6),
        ]
