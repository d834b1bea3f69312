"""Sorting expert: top-down grasp of the target block, lift, carry over the target box, release."""

import numpy as np

from lerobot_ghcbc.experts.base import (
    GRIPPER_CLOSED,
    GRIPPER_OPEN,
    Waypoint,
    WaypointExpert,
    hand_yaw,
    nearest_equivalent_yaw,
    raised,
    top_down_quat,
)
from lerobot_ghcbc.quaternion import quat_yaw

APPROACH_HEIGHT = 0.10  # m above the block centre before descending
CARRY_HEIGHT = 0.20  # m, pinch height while carrying (block clear of box walls and other blocks)
# A 0.20 m carry keeps the target box out of the 75-deg wrist view for about half the carry
# (experiments/diagnostics/target_visibility.py); 0.40 m shows it within the first tenth. Higher carries make
# the demos ~45 steps longer: record and evaluate them with a longer episode length.
CARRY_HEIGHT_RANGE = (0.10, 0.60)  # m: above the box rims, below the arm's comfortable reach
RELEASE_CLEARANCE = 0.02  # m between the block's bottom and the box rim at release


class SortExpert(WaypointExpert):
    """Args:
    carry_height: pinch-point height (m above the table) of the carry from the tray to the box.
    """

    def __init__(self, carry_height: float = CARRY_HEIGHT) -> None:
        super().__init__()
        low, high = CARRY_HEIGHT_RANGE
        if not low <= carry_height <= high:
            raise ValueError(
                f"carry_height={carry_height} m is outside [{low}, {high}]; the default is {CARRY_HEIGHT}"
            )
        self.carry_height = float(carry_height)

    def options(self) -> dict[str, float]:
        return {"carry_height": self.carry_height}

    def waypoints(self, state: dict[str, np.ndarray], ee_pose: np.ndarray) -> list[Waypoint]:
        block = state["target_block_pos"]
        half = float(state["target_block_size"][2]) / 2
        # A cube looks the same every 90 degrees: grasp across the faces nearest the hand's current yaw.
        yaw = nearest_equivalent_yaw(quat_yaw(state["target_block_quat"]), hand_yaw(ee_pose[3:7]), np.pi / 2)
        grasp_q = top_down_quat(yaw)
        grasp = block  # pinch point at the block centre: fingertips 4 mm above the tray
        box = state["target_box_pos"]
        release_z = float(state["target_box_height"][0]) + half + RELEASE_CLEARANCE
        return [
            Waypoint(raised(grasp, APPROACH_HEIGHT), grasp_q, GRIPPER_OPEN, max_speed=0.5),
            Waypoint(grasp, grasp_q, GRIPPER_OPEN, max_speed=0.25, pause_s=0.1),
            Waypoint(grasp, grasp_q, GRIPPER_CLOSED, pause_s=0.35),
            Waypoint(np.r_[grasp[:2], self.carry_height], grasp_q, GRIPPER_CLOSED, max_speed=0.4),
            Waypoint(np.r_[box[:2], self.carry_height], grasp_q, GRIPPER_CLOSED, max_speed=0.5),
            Waypoint(np.r_[box[:2], release_z], grasp_q, GRIPPER_CLOSED, max_speed=0.3, pause_s=0.1),
            Waypoint(np.r_[box[:2], release_z], grasp_q, GRIPPER_OPEN, pause_s=0.5),
            Waypoint(np.r_[box[:2], self.carry_height], grasp_q, GRIPPER_OPEN, max_speed=0.4),
        ]
