"""Reference poses at gripper toggles and the GCBC pose vectors Δa_t, Δp_t.

Segment rule (one rule for the recorder, ``lerobot-ghcbc-annotate`` and inference): the
reference of step t is the pose observed at o_tau, where tau is the last toggle step before t
(see :mod:`lerobot_ghcbc.policy.gripper`), or at o_0 when there was none. The history of step t
holds the steps s with tau < s < t, so ``steps_since_toggle(t) = t - tau - 1`` (tau = -1 before
the first toggle, hence 0 at t = 0).
"""

import numpy as np
import torch

from lerobot_ghcbc.constants import REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE
from lerobot_ghcbc.policy.gripper import DEFAULT_CLOSE_THRESHOLD, DEFAULT_OPEN_THRESHOLD, toggle_steps


def segment_annotations(
    gripper_command: np.ndarray,
    state: np.ndarray,
    ee_pose: np.ndarray | None,
    close_threshold: float = DEFAULT_CLOSE_THRESHOLD,
    open_threshold: float = DEFAULT_OPEN_THRESHOLD,
) -> dict[str, np.ndarray]:
    """Per-frame GHCBC annotations of one episode.

    Args:
        gripper_command: (T,) unnormalised gripper command u_t[gripper] executed at each step.
        state: (T, Ds) joint pose a_t observed at each step.
        ee_pose: (T, De) end-effector pose p_t, or None (then no ``REFERENCE_EE_POSE``).
        close_threshold, open_threshold: the gripper hysteresis (paper Table 3: 0.6 / 0.4).
    Returns:
        float32 arrays keyed by the shared constants: ``REFERENCE_STATE`` (T, Ds) = a_ref,
        ``REFERENCE_EE_POSE`` (T, De) = p_ref, ``STEPS_SINCE_TOGGLE`` (T, 1) = t - tau - 1.
    """
    gripper_command = np.asarray(gripper_command).reshape(-1)
    state = np.asarray(state, dtype=np.float32)
    n_steps = gripper_command.shape[0]
    if state.ndim != 2 or state.shape[0] != n_steps:
        raise ValueError(
            f"state must have shape ({n_steps}, Ds) to match gripper_command; got {state.shape}."
        )
    if ee_pose is not None:
        ee_pose = np.asarray(ee_pose, dtype=np.float32)
        if ee_pose.ndim != 2 or ee_pose.shape[0] != n_steps:
            raise ValueError(
                f"ee_pose must have shape ({n_steps}, De) to match gripper_command; got {ee_pose.shape}."
            )

    # last_toggle[t] = tau(t), the last toggle step strictly before t, or -1 before any.
    last_toggle = np.full(n_steps, -1, dtype=np.int64)
    for tau in toggle_steps(gripper_command, close_threshold, open_threshold):
        last_toggle[tau + 1 :] = tau
    reference_step = np.maximum(last_toggle, 0)  # o_0 is the reference before the first toggle

    annotations = {
        REFERENCE_STATE: state[reference_step].astype(np.float32),
        STEPS_SINCE_TOGGLE: (np.arange(n_steps) - last_toggle - 1).astype(np.float32)[:, None],
    }
    if ee_pose is not None:
        annotations[REFERENCE_EE_POSE] = ee_pose[reference_step].astype(np.float32)
    return annotations


def pose_vector(pose: torch.Tensor, reference_pose: torch.Tensor, gripper_index: int | None) -> torch.Tensor:
    """GC token input concat(Δ, pose) with Δ = pose − reference, the gripper channel excluded.

    This is f_arm = concat(Δa_t, a_t) or f_ee = concat(Δp_t, p_t) of the paper ([code]: the
    difference skips the gripper state, 7 + 8 = 15 values for the Sawyer).

    Args:
        pose: (B, D) normalised a_t or p_t.
        reference_pose: (B, D) normalised a_ref or p_ref.
        gripper_index: channel of the gripper state in ``pose``, or None to keep every channel.
    Returns:
        (B, 2 D - 1) or (B, 2 D) when ``gripper_index`` is None.
    """
    delta = pose - reference_pose
    if gripper_index is not None:
        keep = [i for i in range(pose.shape[-1]) if i != gripper_index]
        delta = delta[..., keep]
    return torch.cat([delta, pose], dim=-1)


def pose_vector_dim(pose_dim: int, gripper_index: int | None) -> int:
    """Width of :func:`pose_vector` for a pose of ``pose_dim`` channels."""
    return 2 * pose_dim - (1 if gripper_index is not None and gripper_index < pose_dim else 0)
