"""Waypoint experts: a plan of end-effector waypoints turned into a smooth, speed-limited EE trajectory.

An expert plans once at reset from the env's privileged state (object poses) and then replays its
trajectory open loop, one EE-pose action (xyz, quaternion x y z w, gripper command) per control
step; the env's IK turns it into joint targets. Between waypoints the position follows a
minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and the orientation a slerp along the same s, so
velocity and acceleration start and end at zero, as in human reaching (Flash & Hogan 1985).
A segment lasts long enough to respect the speed and acceleration caps: the minimum-jerk peaks
are v = 1.875 d / T and a = 5.774 d / T².
"""

import abc
import itertools
from dataclasses import dataclass

import numpy as np

from lerobot_ghcbc.quaternion import matrix_to_quat, quat_angle, slerp, y_axis_yaw

GRIPPER_OPEN, GRIPPER_CLOSED = 0.0, 1.0
_PEAK_VEL, _PEAK_ACC = 1.875, 5.774  # minimum-jerk peak speed and acceleration, in units of d/T, d/T²


@dataclass(frozen=True)
class Waypoint:
    """An EE target; `gripper` is commanded from the start of the segment that leads here."""

    position: np.ndarray  # (3,) m, robot base frame (the pinch point between the finger pads)
    quat: np.ndarray  # (4,) x, y, z, w
    gripper: float  # 0 open, 1 closed
    max_speed: float = 0.4  # m/s, peak linear speed of the segment
    pause_s: float = 0.0  # s to hold still after arriving (let the gripper close, the object settle)


def raised(position: np.ndarray, dz: float) -> np.ndarray:
    """`position` moved up by `dz` m."""
    return np.asarray(position, dtype=np.float64) + np.array([0.0, 0.0, dz])


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress s(τ) on τ ∈ [0, 1]."""
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def top_down_quat(yaw: float) -> np.ndarray:
    """Hand pointing straight down (hand +z = world −z), fingers closing along (cos yaw, sin yaw, 0).

    The hand frame: approach axis +z, fingers close along +y (see `sawyer_mjcf/sawyer.xml`).
    """
    y = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    return matrix_to_quat(np.column_stack([np.cross(y, z), y, z]))


def hand_yaw(q: np.ndarray) -> float:
    """Yaw (rad) of the hand's finger-closing axis (+y) projected on the table, the `top_down_quat` yaw."""
    return y_axis_yaw(q)


def nearest_equivalent_yaw(yaw: float, reference: float, period: float) -> float:
    """The yaw of the set {yaw + k·period} closest to `reference` (symmetric objects, e.g. cubes: π/2)."""
    return reference + (yaw - reference + period / 2.0) % period - period / 2.0


class WaypointExpert(abc.ABC):
    """Plans waypoints at reset and follows them with speed- and acceleration-capped minimum-jerk motion."""

    max_acceleration = 1.5  # m/s², cap on the linear acceleration of every segment
    max_angular_speed = 1.5  # rad/s, peak angular speed of the orientation slerp
    min_segment_s = 0.25  # s, so tiny moves are not instantaneous

    def __init__(self) -> None:
        self._plan = np.zeros((0, 8), dtype=np.float32)
        self._step = 0

    def options(self) -> dict[str, float]:
        """The expert's settings that differ between recordings (kept in the dataset's provenance)."""
        return {}

    @abc.abstractmethod
    def waypoints(self, state: dict[str, np.ndarray], ee_pose: np.ndarray) -> list[Waypoint]:
        """Waypoints from the privileged object state and the current (8,) EE pose."""

    def reset(self, env, obs: dict) -> None:
        """Plan from `env.privileged_state()` (env: the unwrapped `SawyerEnv`) and the first observation."""
        ee_pose = np.asarray(obs["ee_pose"], dtype=np.float64)
        start = Waypoint(ee_pose[:3], ee_pose[3:7], gripper=GRIPPER_OPEN)
        self._plan = self.trajectory(
            [start, *self.waypoints(env.privileged_state(), ee_pose)], env.control_dt
        )
        self._step = 0

    def act(self, obs: dict) -> np.ndarray:
        """The (8,) EE-pose action of the current step; the last waypoint is held after the plan ends."""
        action = self._plan[min(self._step, len(self._plan) - 1)]
        self._step += 1
        return action.copy()

    @property
    def plan_length(self) -> int:
        """Control steps of the planned trajectory (pauses included)."""
        return len(self._plan)

    def segment_duration(self, a: Waypoint, b: Waypoint) -> float:
        distance = float(np.linalg.norm(b.position - a.position))
        return max(
            self.min_segment_s,
            _PEAK_VEL * distance / b.max_speed,
            np.sqrt(_PEAK_ACC * distance / self.max_acceleration),
            _PEAK_VEL * quat_angle(a.quat, b.quat) / self.max_angular_speed,
        )

    def trajectory(self, waypoints: list[Waypoint], dt: float) -> np.ndarray:
        """(T, 8) float32 EE-pose actions through `waypoints` at control period `dt` (s)."""
        rows = []
        q_a = np.asarray(waypoints[0].quat, dtype=np.float64)
        for a, b in itertools.pairwise(waypoints):
            # Keep every quaternion in the hemisphere of the previous one: the action stream never flips sign.
            q_b = np.asarray(b.quat, dtype=np.float64)
            q_b = -q_b if np.dot(q_a, q_b) < 0 else q_b
            n = max(1, int(np.ceil(self.segment_duration(a, b) / dt)))
            s = min_jerk(np.arange(1, n + 1) / n)
            pos = a.position + s[:, None] * (b.position - a.position)
            rows.append(np.column_stack([pos, slerp(q_a, q_b, s), np.full(n, b.gripper)]))
            hold = round(b.pause_s / dt)
            if hold:
                rows.append(np.repeat(rows[-1][-1:], hold, axis=0))
            q_a = q_b
        return np.concatenate(rows).astype(np.float32)
