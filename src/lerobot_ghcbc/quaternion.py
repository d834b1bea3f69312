"""Unit quaternions, in one place: order conversions, the sign rule, products, slerp, angles, yaw.

Order: the public order, in observations, actions, privileged state and every function here unless
its name says otherwise, is (x, y, z, w) (LeRobot, scipy); MuJoCo's ``qpos``/``xquat`` order is
(w, x, y, z), converted only at the MuJoCo boundary (:func:`wxyz_to_xyzw`, :func:`xyzw_to_wxyz`,
:func:`yaw_quat_wxyz`). q and -q are the same rotation; :func:`canonical_quat` picks the sign.
Plain numpy, so the module works without the ``sim`` extra.
"""

from __future__ import annotations

import numpy as np

IDENTITY_QUAT = np.array([0.0, 0.0, 0.0, 1.0])  # (x, y, z, w)


def canonical_quat(q_xyzw: np.ndarray, reference: np.ndarray = IDENTITY_QUAT) -> np.ndarray:
    """The sign of ``q`` (x, y, z, w) in the hemisphere of ``reference``: ``-q if dot(q, reference) < 0``.

    Every quaternion the env reports goes through this one rule. With the identity reference it is
    ``w >= 0`` (object poses, which only turn about z); the end effector uses its home orientation
    (``sawyer_env.HOME_EE_QUAT``), whose hemisphere boundary none of the tasks' hand poses come near,
    so observed EE quaternions never flip sign.
    """
    q = np.asarray(q_xyzw, dtype=np.float64)
    return -q if float(np.dot(q, reference)) < 0.0 else q.copy()


def wxyz_to_xyzw(q: np.ndarray, reference: np.ndarray = IDENTITY_QUAT) -> np.ndarray:
    """MuJoCo (w, x, y, z) -> our public (x, y, z, w), sign canonicalised by :func:`canonical_quat`."""
    return canonical_quat(np.array([q[1], q[2], q[3], q[0]], dtype=np.float64), reference)


def xyzw_to_wxyz(q: np.ndarray) -> np.ndarray:
    """Our public (x, y, z, w) -> MuJoCo (w, x, y, z), float64, sign kept."""
    q = np.asarray(q, dtype=np.float64)
    return np.r_[q[3], q[:3]]


def yaw_quat_wxyz(yaw: float) -> np.ndarray:
    """Rotation about world z by ``yaw`` rad, MuJoCo (w, x, y, z) order."""
    return np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])


def axis_angle_quat(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation by ``angle`` rad about the unit vector ``axis``, (x, y, z, w)."""
    return np.r_[np.asarray(axis, dtype=np.float64) * np.sin(angle / 2), np.cos(angle / 2)]


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` (rotate by b, then by a), (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def quat_angle(q0: np.ndarray, q1: np.ndarray) -> float:
    """Rotation angle (rad) between two unit quaternions, in [0, π] whatever their signs."""
    return 2.0 * float(np.arccos(min(abs(float(np.dot(q0, q1))), 1.0)))


def slerp(q0: np.ndarray, q1: np.ndarray, s: np.ndarray) -> np.ndarray:
    """(N, 4) spherical interpolation between unit quaternions q0 and q1 at fractions s (N,)."""
    dot = float(np.dot(q0, q1))
    if dot < 0.0:  # q and -q are the same rotation: take the short way
        q1, dot = -q1, -dot
    theta = np.arccos(min(dot, 1.0))
    if theta < 1e-6:
        return np.repeat(q0[None], len(s), axis=0)
    out = (np.sin((1.0 - s) * theta)[:, None] * q0 + np.sin(s * theta)[:, None] * q1) / np.sin(theta)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Rotation matrix -> unit quaternion (x, y, z, w), w >= 0."""
    w = np.sqrt(max(0.0, 1.0 + m[0, 0] + m[1, 1] + m[2, 2])) / 2.0
    x = np.sqrt(max(0.0, 1.0 + m[0, 0] - m[1, 1] - m[2, 2])) / 2.0
    y = np.sqrt(max(0.0, 1.0 - m[0, 0] + m[1, 1] - m[2, 2])) / 2.0
    z = np.sqrt(max(0.0, 1.0 - m[0, 0] - m[1, 1] + m[2, 2])) / 2.0
    x = np.copysign(x, m[2, 1] - m[1, 2])
    y = np.copysign(y, m[0, 2] - m[2, 0])
    z = np.copysign(z, m[1, 0] - m[0, 1])
    q = np.array([x, y, z, w])
    return q / np.linalg.norm(q)


def quat_yaw(q: np.ndarray) -> float:
    """Yaw (rad) of the rotated x axis projected on the table, for objects that only turn about z."""
    x, y, z, w = q
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def y_axis_yaw(q: np.ndarray) -> float:
    """Yaw (rad) of the rotated y axis projected on the table."""
    x, y, z, w = q
    y_axis = np.array([2.0 * (x * y - w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + w * x)])
    return float(np.arctan2(y_axis[1], y_axis[0]))


__all__ = [
    "IDENTITY_QUAT",
    "axis_angle_quat",
    "canonical_quat",
    "matrix_to_quat",
    "quat_angle",
    "quat_multiply",
    "quat_yaw",
    "slerp",
    "wxyz_to_xyzw",
    "xyzw_to_wxyz",
    "y_axis_yaw",
    "yaw_quat_wxyz",
]
