"""The toggle / segment / history rules in isolation (gripper.py, pose_vectors.py, history.py)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lerobot_ghcbc.constants import REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE
from lerobot_ghcbc.policy.gripper import gripper_hysteresis, toggle_steps
from lerobot_ghcbc.policy.history import HistoryBuffer, history_valid_mask
from lerobot_ghcbc.policy.pose_vectors import pose_vector, segment_annotations


def test_hysteresis_keeps_state_inside_the_band():
    previous = torch.tensor([0.0, 1.0, 0.0, 1.0, 0.0, 1.0])
    command = torch.tensor([0.5, 0.5, 0.61, 0.39, 0.4, 0.6])
    assert gripper_hysteresis(command, previous).tolist() == [0, 1, 1, 0, 0, 1]


def test_toggle_steps_follow_the_executed_command():
    command = np.array([0.0, 0.5, 0.7, 0.5, 0.45, 0.3, 0.9])
    assert toggle_steps(command).tolist() == [2, 5, 6]


def test_segment_annotations_reference_and_steps_since_toggle():
    command = np.array([0, 0, 1, 1, 1, 0, 0], dtype=np.float32)  # toggles at tau = 2 and 5
    state = np.arange(7 * 2, dtype=np.float32).reshape(7, 2)
    notes = segment_annotations(command, state, state + 100)
    assert notes[STEPS_SINCE_TOGGLE][:, 0].tolist() == [0, 1, 2, 0, 1, 2, 0]
    # reference = pose at o_tau for t > tau, o_0 before the first toggle.
    assert notes[REFERENCE_STATE][:, 0].tolist() == [0, 0, 0, 4, 4, 4, 10]
    np.testing.assert_array_equal(notes[REFERENCE_EE_POSE], notes[REFERENCE_STATE] + 100)
    assert {v.dtype for v in notes.values()} == {np.dtype(np.float32)}
    assert notes[STEPS_SINCE_TOGGLE].shape == (7, 1)
    assert REFERENCE_EE_POSE not in segment_annotations(command, state, None)


def test_segment_annotations_rejects_mismatched_lengths():
    with pytest.raises(ValueError, match="state must have shape"):
        segment_annotations(np.zeros(3), np.zeros((4, 8)), None)


def test_history_mask_counts_back_from_the_current_step():
    valid = history_valid_mask(torch.tensor([[0.0], [2.0], [9.0]]), None, 4)
    assert valid.tolist() == [[False] * 4, [False, False, True, True], [True] * 4]
    is_pad = torch.tensor([[False] * 4, [False] * 4, [True, False, False, False]])
    assert history_valid_mask(torch.tensor([0.0, 2.0, 9.0]), is_pad, 4)[2].tolist() == [
        False,
        True,
        True,
        True,
    ]


def test_pose_vector_excludes_the_gripper_from_the_difference():
    pose, reference = torch.arange(8.0)[None], torch.ones(8)[None]
    f = pose_vector(pose, reference, gripper_index=7)
    assert f.shape == (1, 15)
    torch.testing.assert_close(f[0, :7], torch.arange(7.0) - 1)
    torch.testing.assert_close(f[0, 7:], pose[0])


def test_fifo_stays_bounded_over_a_long_rollout():
    k, buffer = 5, HistoryBuffer(5)
    sizes = set()
    for t in range(1000):
        buffer.push(torch.full((2, 3), float(t)), torch.full((2, 4), float(t)))
        if t % 97 == 0:
            buffer.clear(torch.tensor([True, False]))
        assert len(buffer) <= k
        sizes.add((buffer.actions.shape, buffer.vision.shape))
    assert sizes == {((2, k, 3), (2, k, 4))}  # fixed-size storage: memory does not grow
    actions, _, valid = buffer.window(2, 3, 4, torch.zeros(1))
    assert valid[1].all() and actions[1, :, 0].tolist() == [995.0, 996.0, 997.0, 998.0, 999.0]
