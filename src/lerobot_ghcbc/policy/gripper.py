"""The gripper toggle rule (paper Algorithm 2, step 5), shared by annotation and inference.

The gripper state g is a hysteresis of the *unnormalised* gripper command u[gripper]
(0 = open, 1 = closed): g becomes 1 when the command exceeds ``close_threshold``, 0 when it
falls below ``open_threshold``, and keeps its previous value in between. A toggle is a change
of g with respect to g_ref, the state at the last toggle (g_ref = 0, open, at episode start).
"""

import numpy as np
import torch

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
