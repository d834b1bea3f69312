"""The gripper toggle rule (paper Algorithm 2, step 5) and the segments it cuts an episode into.

One rule for the recorder, ``lerobot-ghcbc-annotate`` (datasets) and inference (policy), so it
lives outside both packages.

The gripper state g is a hysteresis of the *unnormalised* gripper command u[gripper]
(0 = open, 1 = closed): g becomes 1 when the command exceeds ``close_threshold``, 0 when it
falls below ``open_threshold``, and keeps its previous value in between. A toggle is a change
of g with respect to g_ref, the state at the last toggle (g_ref = 0, open, at episode start).

Segment rule: the reference of step t is the pose observed at o_tau, where tau is the last toggle
step before t, or at o_0 when there was none. The history of step t holds the steps s with
tau < s < t, so ``steps_since_toggle(t) = t - tau - 1`` (tau = -1 before the first toggle, hence 0
at t = 0).
"""

import json
from pathlib import Path

import numpy as np
import torch

from lerobot_ghcbc.constants import ANNOTATION_INFO, REFERENCE_EE_POSE, REFERENCE_STATE, STEPS_SINCE_TOGGLE

DEFAULT_CLOSE_THRESHOLD = 0.6  # paper Table 3
DEFAULT_OPEN_THRESHOLD = 0.4  # paper Table 3


def check_thresholds(close_threshold: float, open_threshold: float) -> None:
    """Raise ``ValueError`` unless ``open_threshold <= close_threshold`` (a hysteresis band)."""
    if not open_threshold <= close_threshold:
        raise ValueError(
            f"gripper thresholds: open_threshold={open_threshold} must not exceed "
            f"close_threshold={close_threshold}; use e.g. close 0.6 / open 0.4 (paper Table 3)."
        )


def gripper_hysteresis(
    command: torch.Tensor,
    previous_state: torch.Tensor,
    close_threshold: float = DEFAULT_CLOSE_THRESHOLD,
    open_threshold: float = DEFAULT_OPEN_THRESHOLD,
) -> torch.Tensor:
    """g = 1 if command > close, 0 if command < open, else ``previous_state``.

    Args:
        command: (B,) unnormalised gripper command u_t[gripper].
        previous_state: (B,) gripper state g_ref in {0, 1} (any dtype).
    Returns:
        (B,) new gripper state, dtype of ``previous_state``.
    """
    closed = torch.ones_like(previous_state)
    opened = torch.zeros_like(previous_state)
    state = torch.where(command > close_threshold, closed, previous_state)
    return torch.where(command < open_threshold, opened, state)


def toggle_steps(
    gripper_command: np.ndarray,
    close_threshold: float = DEFAULT_CLOSE_THRESHOLD,
    open_threshold: float = DEFAULT_OPEN_THRESHOLD,
) -> np.ndarray:
    """Steps tau at which the executed command u_tau toggles the gripper state.

    Args:
        gripper_command: (T,) unnormalised gripper commands of one episode.
    Returns:
        (n_toggles,) int64 array of toggle steps, increasing.
    """
    check_thresholds(close_threshold, open_threshold)
    command = torch.as_tensor(np.asarray(gripper_command, dtype=np.float64))
    state = torch.zeros((), dtype=torch.float64)  # g_ref = 0: open at episode start
    toggles = []
    for t in range(command.shape[0]):
        new_state = gripper_hysteresis(command[t], state, close_threshold, open_threshold)
        if new_state != state:
            toggles.append(t)
            state = new_state
    return np.asarray(toggles, dtype=np.int64)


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


__all__ = [
    "DEFAULT_CLOSE_THRESHOLD",
    "DEFAULT_OPEN_THRESHOLD",
    "check_thresholds",
    "gripper_hysteresis",
    "segment_annotations",
    "toggle_steps",
]


def write_annotation_info(root: Path, gripper_index: int, thresholds: tuple[float, float]) -> None:
    """Record how the annotations were segmented (meta/ghcbc_annotations.json), so that training
    can refuse a policy whose toggle thresholds would segment inference differently."""
    info = {"gripper_index": gripper_index, "gripper_close_threshold": thresholds[0],
            "gripper_open_threshold": thresholds[1]}  # fmt: skip
    (Path(root) / ANNOTATION_INFO).write_text(json.dumps(info, indent=2) + "\n")


def read_annotation_info(root: str | Path | None) -> dict | None:
    """What :func:`write_annotation_info` stored, or None (another tool's or an older dataset)."""
    path = None if root is None else Path(root) / ANNOTATION_INFO
    return json.loads(path.read_text()) if path is not None and path.is_file() else None
