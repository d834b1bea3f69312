"""Basketball: pick up the ball and drop it through the hoop (RLBench's basketball_in_hoop)."""

from __future__ import annotations

import mujoco
import numpy as np

from lerobot_ghcbc.envs.tasks.base import Task
from lerobot_ghcbc.envs.tasks.contacts import LIFT_HEIGHT, Hand
from lerobot_ghcbc.quaternion import wxyz_to_xyzw, yaw_quat_wxyz

BALL_RADIUS = 0.0225  # m (45 mm ball)
BALL_AREA_CENTRE = np.array([0.55, -0.05])
BALL_AREA = 0.2  # m, square side
HOOP_BASE = np.array([0.92, 0.22, 0.0])
HOOP_YAW_RANGE = np.pi / 4  # paper: base rotation randomised +-pi/4
RIM_RADIUS = 0.06  # m, centre line of the rim tube
SUCCESS_DEPTH = 0.10  # m: success volume = cylinder of RIM_RADIUS from the rim plane down this far
# Failure analysis: a ball let go within this distance (m) of the rim's circle, horizontally, and no lower
# than this below the rim plane "missed the hoop"; elsewhere it was "dropped".
NEAR_HOOP = 0.08
BELOW_RIM = 0.05


class BasketballTask(Task):
    name = "basketball"
    xml = "basketball.xml"
    step_limit = 200

    def reset(self, data: mujoco.MjData, rng: np.random.Generator) -> None:
        xy = BALL_AREA_CENTRE + rng.uniform(-0.5, 0.5, 2) * BALL_AREA
        self.set_free_pose(data, "ball", np.r_[xy, BALL_RADIUS], np.array([1.0, 0, 0, 0]))
        self.set_mocap_pose(data, "hoop_base", HOOP_BASE, yaw_quat_wxyz(rng.uniform(-1, 1) * HOOP_YAW_RANGE))
        self.description = "put the ball in the hoop"
        self._hand = Hand(self.model)
        self._lifted = self._holding = self._released_near_hoop = False

    def ball_in_hoop(self, data: mujoco.MjData) -> bool:
        rim = data.body("hoop_rim")
        local = rim.xmat.reshape(3, 3).T @ (data.body("ball").xpos - rim.xpos)
        return bool(np.hypot(local[0], local[1]) < RIM_RADIUS and -SUCCESS_DEPTH < local[2] < 0.0)

    def is_success(self, data: mujoco.MjData) -> bool:
        return self.ball_in_hoop(data)

    def track(self, data: mujoco.MjData) -> None:
        held = self._hand.holds(data, "ball")
        self._lifted |= held and data.body("ball").xpos[2] > BALL_RADIUS + LIFT_HEIGHT
        if self._holding and not held:
            self._released_near_hoop = self._near_hoop(data)
        self._holding = held and self._lifted

    def failure(self, data: mujoco.MjData) -> str:
        if self._hand.holds(data, "ball"):
            return "timeout"
        if self._lifted:
            return "missed_hoop" if self._released_near_hoop else "dropped"
        return "no_grasp"

    def held_over_goal(self, data: mujoco.MjData) -> bool:
        return self._hand.holds(data, "ball") and self._near_hoop(data)

    def _near_hoop(self, data: mujoco.MjData) -> bool:
        rim = data.body("hoop_rim")
        local = rim.xmat.reshape(3, 3).T @ (data.body("ball").xpos - rim.xpos)
        return bool(np.hypot(local[0], local[1]) < RIM_RADIUS + NEAR_HOOP and local[2] > -BELOW_RIM)

    def goal_opening(self, data: mujoco.MjData) -> np.ndarray:
        """(5, 3), world frame: the rim's centre, then four points on the rim circle (rim x, -x, y, -y)."""
        rim = data.body("hoop_rim")
        local = np.array([[0, 0, 0], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]) * RIM_RADIUS
        return rim.xpos + local @ rim.xmat.reshape(3, 3).T

    def privileged_state(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        rim = data.body("hoop_rim")
        return {
            "ball_pos": data.body("ball").xpos.copy(),
            "ball_radius": np.array([BALL_RADIUS]),
            "hoop_rim_pos": rim.xpos.copy(),
            "hoop_rim_quat": wxyz_to_xyzw(rim.xquat),
            "hoop_rim_radius": np.array([RIM_RADIUS]),
            "goal_opening": self.goal_opening(data),
        }
