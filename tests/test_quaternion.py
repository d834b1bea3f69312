"""The quaternion module: orders, the sign rule, products against MuJoCo's, yaw and angles."""

from __future__ import annotations

import numpy as np
import pytest

from lerobot_ghcbc.quaternion import (
    IDENTITY_QUAT,
    axis_angle_quat,
    canonical_quat,
    matrix_to_quat,
    quat_angle,
    quat_multiply,
    quat_yaw,
    slerp,
    wxyz_to_xyzw,
    xyzw_to_wxyz,
    y_axis_yaw,
    yaw_quat_wxyz,
)


def _random_unit_quats(n: int, seed: int = 0) -> np.ndarray:
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_orders_round_trip_and_the_sign_rule() -> None:
    for q in _random_unit_quats(20):
        q = canonical_quat(q)  # w >= 0 (identity reference)
        assert q[3] >= 0
        np.testing.assert_array_equal(wxyz_to_xyzw(xyzw_to_wxyz(q)), q)
        np.testing.assert_array_equal(canonical_quat(-q), q)
        reference = -q
        np.testing.assert_array_equal(canonical_quat(q, reference), -q)
    np.testing.assert_array_equal(wxyz_to_xyzw(np.array([1.0, 0, 0, 0])), IDENTITY_QUAT)


def test_product_and_axis_angle_are_bit_identical_to_mujoco() -> None:
    """The experts' plans (basketball's tilted release) did not change when these replaced MuJoCo's."""
    mujoco = pytest.importorskip("mujoco")
    rng = np.random.default_rng(1)
    for a, b in zip(_random_unit_quats(50, 2), _random_unit_quats(50, 3), strict=True):
        ref = np.empty(4)
        mujoco.mju_mulQuat(ref, xyzw_to_wxyz(a), xyzw_to_wxyz(b))
        np.testing.assert_array_equal(quat_multiply(a, b), np.r_[ref[1:], ref[0]])
        axis, angle = np.r_[rng.normal(size=2), 0.0], rng.uniform(-np.pi, np.pi)
        axis /= np.linalg.norm(axis)
        mujoco.mju_axisAngle2Quat(ref, axis, angle)
        np.testing.assert_array_equal(axis_angle_quat(axis, angle), np.r_[ref[1:], ref[0]])


def test_yaw_rotations_compose_and_read_back() -> None:
    a, b = 0.4, -1.1
    qa, qb = wxyz_to_xyzw(yaw_quat_wxyz(a)), wxyz_to_xyzw(yaw_quat_wxyz(b))
    assert quat_yaw(quat_multiply(qa, qb)) == pytest.approx(a + b)
    assert y_axis_yaw(qa) == pytest.approx(a + np.pi / 2)
    c, s = np.cos(a), np.sin(a)
    np.testing.assert_allclose(matrix_to_quat(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])), qa, atol=1e-12)
    np.testing.assert_allclose(axis_angle_quat(np.array([0.0, 0, 1]), a), qa, atol=1e-15)


def test_angle_ignores_sign_and_slerp_halves_it() -> None:
    q0 = IDENTITY_QUAT
    q1 = axis_angle_quat(np.array([1.0, 0, 0]), 1.2)
    assert quat_angle(q1, -q1) == pytest.approx(0.0, abs=1e-7)
    assert quat_angle(q0, -q1) == pytest.approx(1.2)
    mid = slerp(q0, -q1, np.array([0.5]))[0]  # the short way, whatever the sign of q1
    assert quat_angle(q0, mid) == pytest.approx(0.6) and quat_angle(mid, q1) == pytest.approx(0.6)
