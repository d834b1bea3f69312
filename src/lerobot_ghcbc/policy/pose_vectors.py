"""Reference poses at gripper toggles and the GCBC pose vectors Δa_t, Δp_t.

Segment rule (one rule for the recorder, ``lerobot-ghcbc-annotate`` and inference): the
reference of step t is the pose observed at o_tau, where tau is the last toggle step before t
(see :mod:`lerobot_ghcbc.policy.gripper`), or at o_0 when there was none. The history of step t
holds the steps s with tau < s < t, so ``steps_since_toggle(t) = t - tau - 1`` (tau = -1 before
the first toggle, hence 0 at t = 0).
"""

import torch

from lerobot_ghcbc.segments import segment_annotations

__all__ = ["pose_vector", "pose_vector_dim", "segment_annotations"]  # the rule lives in segments.py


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
