"""Training-time cache of per-dataset-frame pooled vision features (cheap history mode).

The embedding-caching idea of Past-Token Prediction (Torne et al. 2025): the pooled, projected
feature of a frame (D values, detached) is stored when the frame is the *current* frame of a
sample, keyed by its global dataset index, and reused when the frame later appears in another
sample's history. Only the current frame is loaded, so a miss cannot be encoded: never-written
entries, and entries older than ``refresh_steps`` training steps when that is set, are misses,
which the caller masks out of the history (the action slot of that step stays valid). With
random sampling every frame is a current frame about once per epoch, so after the first epoch
almost every entry is written and at most about an epoch old. The buffers are not persistent:
checkpoints do not carry the cache.
"""

import torch
from torch import nn


class VisionFeatureCache(nn.Module):
    """Features (N, D) and the training step each entry was written at (-1: never)."""

    def __init__(self, feature_dim: int, size: int, refresh_steps: int | None) -> None:
        super().__init__()
        self.refresh_steps = refresh_steps
        self.register_buffer("features", torch.zeros(size, feature_dim), persistent=False)
        self.register_buffer("written_at", torch.full((size,), -1, dtype=torch.long), persistent=False)

    def _ensure_size(self, max_index: int) -> None:
        size = self.features.shape[0]
        if max_index < size:
            return
        new_size = max(max_index + 1, 2 * size)  # amortised growth when the dataset size is unknown
        grow = new_size - size
        self.features = torch.cat([self.features, self.features.new_zeros(grow, self.features.shape[1])])
        self.written_at = torch.cat([self.written_at, self.written_at.new_full((grow,), -1)])

    def lookup(self, index: torch.Tensor, step: int) -> tuple[torch.Tensor, torch.Tensor]:
        """Features of dataset frames ``index`` (...) -> (..., D) and hit flags (...) bool."""
        self._ensure_size(int(index.max()))
        written_at = self.written_at[index]
        hit = written_at >= 0
        if self.refresh_steps is not None:
            hit &= step - written_at <= self.refresh_steps
        return self.features[index], hit

    def write(self, index: torch.Tensor, features: torch.Tensor, step: int) -> None:
        """Store detached ``features`` (N, D) for dataset frames ``index`` (N,) at training ``step``."""
        self._ensure_size(int(index.max()))
        self.features[index] = features.detach().to(self.features.dtype)
        self.written_at[index] = step
