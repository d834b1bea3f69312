"""End-effector pose -> joint targets with mink (differential IK iterated to convergence).

Each call starts from the measured joint configuration and runs Levenberg-Marquardt-damped
differential IK steps under a prebuilt joint-limit constraint, so the result is a deterministic
function of (current joints, target pose): replaying its output in joint space reproduces a run.
"""

from __future__ import annotations

from importlib.resources import files

import mink
import mujoco
import numpy as np

from lerobot_ghcbc.world import MJCF_PACKAGE, ROBOT_XML

TCP_SITE = "pinch"


class SawyerIK:
    """IK on the robot-only model (``sawyer.xml``): the task objects don't change the arm's kinematics
    and would only enlarge the QP."""

    def __init__(
        self,
        home_q: np.ndarray,
        max_iters: int = 20,
        pos_tol: float = 5e-4,
        rot_tol: float = np.deg2rad(0.3),
        posture_cost: float = 1e-4,
    ) -> None:
        path = files(MJCF_PACKAGE) / ROBOT_XML
        self.model = mujoco.MjModel.from_xml_path(str(path))
        self.configuration = mink.Configuration(self.model)
        self.frame_task = mink.FrameTask(
            TCP_SITE, "site", position_cost=1.0, orientation_cost=0.3, lm_damping=1e-3
        )
        # A weak pull to the home posture resolves the 7-DoF arm's redundancy repeatably.
        self.posture_task = mink.PostureTask(self.model, cost=posture_cost)
        q_home = np.zeros(self.model.nq)
        q_home[:7] = home_q
        self.posture_task.set_target(q_home)
        self.limits = [mink.ConfigurationLimit(self.model)]  # prebuilt: mink rebuilds it per call if None
        self.max_iters, self.pos_tol, self.rot_tol = max_iters, pos_tol, rot_tol

    def solve(
        self, q_arm: np.ndarray, pos: np.ndarray, quat_wxyz: np.ndarray
    ) -> tuple[np.ndarray, float, float]:
        """Joint targets (7,) reaching the TCP pose, and the residual position (m) / rotation (rad) error."""
        q = np.zeros(self.model.nq)
        q[:7] = q_arm
        self.configuration.update(q)
        target = mink.SE3.from_rotation_and_translation(
            mink.SO3(np.asarray(quat_wxyz, float)), np.asarray(pos, float)
        )
        self.frame_task.set_target(target)
        pos_err, rot_err = self._errors(target)
        for _ in range(self.max_iters):
            if pos_err < self.pos_tol and rot_err < self.rot_tol:
                break
            # dt = 1 turns the velocity QP into a Gauss-Newton step on the pose error.
            vel = mink.solve_ik(
                self.configuration,
                [self.frame_task, self.posture_task],
                1.0,
                "daqp",
                damping=1e-6,
                limits=self.limits,
            )
            self.configuration.integrate_inplace(vel, 1.0)
            pos_err, rot_err = self._errors(target)
        return self.configuration.q[:7].copy(), pos_err, rot_err

    def _errors(self, target: mink.SE3) -> tuple[float, float]:
        current = self.configuration.get_transform_frame_to_world(TCP_SITE, "site")
        delta = current.inverse() @ target
        return float(np.linalg.norm(target.translation() - current.translation())), float(
            np.linalg.norm(delta.rotation().log())
        )
