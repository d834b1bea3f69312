"""The HCBC history window: masks for training, FIFO buffers for inference (one rule).

History slot i in [0, k) holds the step t − (k − i): slots are chronological, the most recent
step (t − 1) sits in slot k − 1 and padding is on the left. The slot of offset −j (j = 1..k) is
valid iff j <= steps_since_toggle(t) (the step lies after the last gripper toggle, see
:mod:`lerobot_ghcbc.policy.pose_vectors`) and the dataset frame exists (not ``*_is_pad``).
Inference keeps the same layout in :class:`HistoryBuffer`, which is cleared at toggles, so both
paths give the same tensors for the same episode.
"""

import torch


def history_valid_mask(
    steps_since_toggle: torch.Tensor, history_is_pad: torch.Tensor | None, history_length: int
) -> torch.Tensor:
    """Which of the k history slots hold a real step of the current segment.

    Args:
        steps_since_toggle: (B,) or (B, 1) t − tau − 1 (float or int).
        history_is_pad: (B, k) dataset padding flags of the slots t−k..t−1, or None.
        history_length: k.
    Returns:
        (B, k) bool, True where the slot is valid (False = padding, masked out).
    """
    steps = steps_since_toggle.reshape(-1, 1)
    offsets = torch.arange(history_length, 0, -1, device=steps.device)  # j = k, ..., 1 for slots 0..k-1
    valid = offsets.unsqueeze(0) <= steps.round().long()
    if history_is_pad is not None:
        valid = valid & ~history_is_pad.bool()
    return valid


class HistoryBuffer:
    """Inference FIFOs of pooled vision features and executed (normalised) actions, per env.

    Fixed-size tensors (B, k, ·) right-aligned like the training window, plus a per-env count of
    valid slots; pushing shifts left by one, so memory never grows with the rollout length.
    """

    def __init__(self, history_length: int) -> None:
        self.history_length = history_length
        self.reset()

    def reset(self) -> None:
        """Forget everything (episode start)."""
        self.vision: torch.Tensor | None = None  # (B, k, D)
        self.actions: torch.Tensor | None = None  # (B, k, A)
        self.count: torch.Tensor | None = None  # (B,) valid slots, <= k

    def _allocate(self, action: torch.Tensor, vision_feature: torch.Tensor | None) -> None:
        batch_size = action.shape[0]
        self.actions = action.new_zeros(batch_size, self.history_length, action.shape[-1])
        if vision_feature is not None:
            self.vision = vision_feature.new_zeros(batch_size, self.history_length, vision_feature.shape[-1])
        self.count = torch.zeros(batch_size, dtype=torch.long, device=action.device)

    def push(self, action: torch.Tensor, vision_feature: torch.Tensor | None) -> None:
        """Append step t's executed action u_t (B, A) and pooled vision feature (B, D) (or None)."""
        if self.actions is None:
            self._allocate(action, vision_feature)
        self.actions = torch.cat([self.actions[:, 1:], action.unsqueeze(1)], dim=1)
        if vision_feature is not None:
            self.vision = torch.cat([self.vision[:, 1:], vision_feature.unsqueeze(1)], dim=1)
        self.count = torch.clamp(self.count + 1, max=self.history_length)

    def clear(self, envs: torch.Tensor) -> None:
        """Empty the FIFOs of the envs flagged in ``envs`` (B,) bool (a gripper toggle)."""
        if self.count is not None:
            self.count = torch.where(envs, torch.zeros_like(self.count), self.count)

    def __len__(self) -> int:
        """Largest number of valid slots over the envs (<= k)."""
        return 0 if self.count is None else int(self.count.max())

    def window(
        self, batch_size: int, action_dim: int, feature_dim: int | None, like: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor | None, torch.Tensor]:
        """The history tensors of the current step.

        Returns:
            actions (B, k, A), vision (B, k, D) or None, valid mask (B, k) bool. Invalid slots
            are zeroed so that the values equal the training path's masked slots exactly.
        """
        k = self.history_length
        if self.count is None:
            actions = like.new_zeros(batch_size, k, action_dim)
            vision = None if feature_dim is None else like.new_zeros(batch_size, k, feature_dim)
            return actions, vision, torch.zeros(batch_size, k, dtype=torch.bool, device=like.device)
        valid = history_valid_mask(self.count, None, k)
        actions = self.actions * valid.unsqueeze(-1)
        vision = None if self.vision is None else self.vision * valid.unsqueeze(-1)
        return actions, vision, valid
