"""Scripted-waypoint helpers for the env tests (a minimal stand-in for issue 3's experts)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def top_down_quat(yaw: float) -> np.ndarray:
    """Gripper pointing down (hand z = -world z), fingers closing along (cos yaw, sin yaw); quat x y z w."""
    y = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    quat = Rotation.from_matrix(np.column_stack([np.cross(y, z), y, z])).as_quat()
    return -quat if quat[3] < 0 else quat


def grasp_yaw(block_quat_xyzw: np.ndarray, home_yaw: float = np.deg2rad(100)) -> float:
    """Finger axis perpendicular to a cube face, the one of four nearest the home hand yaw."""
    block_yaw = Rotation.from_quat(block_quat_xyzw).as_euler("xyz")[2]
    candidates = block_yaw + np.arange(-4, 5) * np.pi / 2
    return float(candidates[np.argmin(np.abs(candidates - home_yaw))])


def move(env, pos, quat, grip: float, steps: int) -> tuple[dict, dict]:
    """Linear interpolation from the current TCP position to ``pos`` over ``steps`` control steps."""
    start = env.unwrapped.ee_pose()[:3]
    obs, info = None, {}
    for s in range(1, steps + 1):
        p = start + (np.asarray(pos) - start) * s / steps
        obs, _, _, _, info = env.step(np.r_[p, quat, grip].astype(np.float32))
    return obs, info
