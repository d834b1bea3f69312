"""Basketball expert: top-down grasp of the ball, lift above the backboard, move over the rim, drop.

The hoop stands at the far edge of the reach: holding the hand straight down over the rim needs the
elbow (`right_j3`) almost straight, the arm's elbow singularity, and the IK crosses it by rolling the
upper arm (`right_j2` jumped 0.17-0.27 rad per step, the arm lagged ~10 cm and dropped the ball beside
the hoop on some seeds). Over the hoop the hand therefore leans `RELEASE_TILT` outward (approach axis
tipped away from the robot base): the wrist sits closer to the base and the elbow stays bent
(`right_j3` >= ~0.7 rad); the released ball still falls straight down.
"""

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
from lerobot_ghcbc.quaternion import axis_angle_quat, quat_multiply

GRASP_ABOVE_CENTRE = 0.004  # m: pinch point just above the ball centre, fingertips clear of the table
APPROACH_HEIGHT = 0.06  # m above the grasp where the slow final descent starts
CARRY_ABOVE_RIM = 0.17  # m: the ball and the hand pass over the backboard (its top is 0.12 m above the rim)
RELEASE_ABOVE_RIM = 0.06  # m, ball centre above the rim plane at release
RELEASE_TILT = np.deg2rad(25.0)  # rad the hand leans outward over the hoop, keeping the elbow bent


def tilted_outward(q: np.ndarray, position: np.ndarray, angle: float) -> np.ndarray:
    """`q` (x, y, z, w) turned by `angle` about the horizontal axis perpendicular to the base->`position`
    direction, so a downward approach axis tips away from the robot base."""
    radial = np.r_[position[:2], 0.0] / np.linalg.norm(position[:2])
    axis = np.cross(radial, [0.0, 0.0, 1.0])
    return quat_multiply(axis_angle_quat(axis, angle), q)


class BasketballExpert(WaypointExpert):
    def waypoints(self, state: dict[str, np.ndarray], ee_pose: np.ndarray) -> list[Waypoint]:
        q = top_down_quat(hand_yaw(ee_pose[3:7]))  # the ball is round: keep the hand's yaw
        grasp = raised(state["ball_pos"], GRASP_ABOVE_CENTRE)
        rim = state["hoop_rim_pos"]
        carry = np.r_[rim[:2], rim[2] + CARRY_ABOVE_RIM]
        release = np.r_[rim[:2], rim[2] + RELEASE_ABOVE_RIM]
        q_hoop = tilted_outward(q, rim, RELEASE_TILT)
        # The home pose hovers near the hoop: first go over the ball at carry height, then straight down.
        return [
            Waypoint(np.r_[grasp[:2], max(carry[2], ee_pose[2])], q, GRIPPER_OPEN, max_speed=0.5),
            Waypoint(raised(grasp, APPROACH_HEIGHT), q, GRIPPER_OPEN, max_speed=0.5),
            Waypoint(grasp, q, GRIPPER_OPEN, max_speed=0.25, pause_s=0.1),
            Waypoint(grasp, q, GRIPPER_CLOSED, pause_s=0.35),
            Waypoint(np.r_[grasp[:2], carry[2]], q, GRIPPER_CLOSED, max_speed=0.5),
            Waypoint(carry, q_hoop, GRIPPER_CLOSED, max_speed=0.5),
            Waypoint(release, q_hoop, GRIPPER_CLOSED, max_speed=0.3, pause_s=0.1),
            Waypoint(release, q_hoop, GRIPPER_OPEN, pause_s=0.6),
        ]
