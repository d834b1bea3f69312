"""Vision trunks trained from scratch must see: distinct images give distinct features, and
gradients reach the first layer. Frozen batch-norm with random weights fails this (it is the
identity, and a random EfficientNet then maps every image to ~0)."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.policy.backbones import build_backbone, resolve_norm
from lerobot_ghcbc.policy.configuration_ghcbc import SUPPORTED_BACKBONES
from tests.policy.policy_helpers import tiny_config


@pytest.mark.parametrize("name", SUPPORTED_BACKBONES)
def test_random_trunk_sees_and_learns(name):
    torch.manual_seed(0)
    backbone = build_backbone(name, weights=None)  # auto -> group_norm without weights
    assert not any(isinstance(m, nn.BatchNorm2d) for m in backbone.modules())
    images = torch.rand(2, 3, 64, 96)
    features = backbone(images)
    assert features.shape[:2] == (2, backbone.out_channels)
    assert float(features.detach().std()) > 1e-2, "features collapsed"
    assert float((features[0] - features[1]).detach().abs().mean()) > 1e-3, "two images encode the same"
    features.pow(2).mean().backward()
    first = next(p for p in backbone.parameters() if p.dim() == 4)
    assert float(first.grad.abs().mean()) > 1e-8, "no gradient reaches the first convolution"


def test_frozen_batch_norm_without_weights_is_blind_for_efficientnet():
    """Why the default for a trunk from scratch is GroupNorm: the measured failure of the old default."""
    torch.manual_seed(0)
    backbone = build_backbone("efficientnet_b0", weights=None, norm="frozen_batch_norm")
    features = backbone(torch.rand(2, 3, 64, 96))
    assert float((features[0] - features[1]).abs().mean()) < 1e-6


def test_group_norm_encodes_a_frame_independently_of_its_batch():
    torch.manual_seed(0)
    backbone = build_backbone("resnet18", weights=None).train()
    frame = torch.rand(1, 3, 64, 96)
    alone = backbone(frame)
    in_batch = backbone(torch.cat([frame, torch.rand(3, 3, 64, 96)]))[:1]
    torch.testing.assert_close(alone, in_batch)


def test_norm_resolution_is_recorded_in_the_config():
    assert resolve_norm("auto", "DEFAULT") == "frozen_batch_norm"
    assert resolve_norm("auto", None) == "group_norm"
    assert (
        tiny_config(vision_backbone="resnet18", pretrained_backbone_weights=None).backbone_norm
        == "group_norm"
    )
    # small_cnn has no pretrained weights: DEFAULT means none there
    assert tiny_config(pretrained_backbone_weights="DEFAULT").pretrained_backbone_weights is None
    with pytest.raises(GHCBCConfigError, match="backbone_norm"):  # not a ValueError: see errors.py
        tiny_config(backbone_norm="batch_norm")
