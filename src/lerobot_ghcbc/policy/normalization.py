"""The gripper command in the env's units, from the policy's normalised action.

The hysteresis thresholds (0.6 / 0.4) are in the env's units, but the policy emits normalised
actions. Every LeRobot normalisation mode is affine per channel, so the raw command is
``normalised * scale + offset``; both numbers are read off LeRobot's own
``UnnormalizerProcessorStep`` (at 0 and 1) rather than re-deriving its maths, and the policy keeps
them in persistent buffers, so a checkpoint loaded without dataset statistics still knows them.
"""

from typing import Any

import torch
from lerobot.processor import TransitionKey, UnnormalizerProcessorStep, create_transition

from lerobot_ghcbc.constants import ACTION
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig


def gripper_denormalisation(
    config: GHCBCConfig, dataset_stats: dict[str, dict[str, Any]] | None
) -> tuple[float, float]:
    """(scale, offset) of the gripper channel; (1, 0) without statistics (from_pretrained then
    overwrites the buffers from model.safetensors)."""
    index = config.gripper_index
    stats = (dataset_stats or {}).get(ACTION)
    if index is None or stats is None or config.action_feature is None:
        return 1.0, 0.0
    step = UnnormalizerProcessorStep(
        features={ACTION: config.action_feature},
        norm_map=config.normalization_mapping,
        stats={ACTION: stats},
    )
    action_dim = config.action_feature.shape[0]
    probe = torch.stack([torch.zeros(action_dim), torch.ones(action_dim)])  # normalised 0 and 1
    raw = step(create_transition(action=probe))[TransitionKey.ACTION][:, index]
    return float(raw[1] - raw[0]), float(raw[0])
