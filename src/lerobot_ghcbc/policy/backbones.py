"""Vision backbones: image (B, 3, H, W) -> feature map (B, C, h, w).

Every normalisation layer is independent of the batch, so a frame encodes the same in training,
in the feature cache and at inference:
- ``frozen_batch_norm`` (LeRobot's ACT): BatchNorm with fixed statistics. Meant for ImageNet
  weights; with random weights it is the identity, i.e. no normalisation at all (a random
  EfficientNet-B0 then maps every image to ~0).
- ``group_norm`` (LeRobot's Diffusion Policy with ``use_group_norm``): trainable, for trunks
  trained from scratch.
"""

import contextlib
import contextvars
import math
from collections.abc import Callable, Iterator

import torch
import torchvision
from torch import nn
from torchvision.models._utils import IntermediateLayerGetter
from torchvision.ops.misc import FrozenBatchNorm2d

SMALL_CNN_CHANNELS = (32, 64, 128, 192, 256)
SMALL_CNN_GROUPS = 8  # its GroupNorm since the first release: checkpoints depend on it
BACKBONE_NORMS = ("auto", "frozen_batch_norm", "group_norm")
MAX_GROUPS = 32  # GroupNorm's usual 32 groups (Wu & He 2018), fewer where channels don't divide

# Set while a checkpoint is loaded: its model.safetensors holds every backbone weight, so the
# ImageNet download (impossible offline) is skipped. Only the architecture is built.
_SKIP_WEIGHT_DOWNLOAD = contextvars.ContextVar("ghcbc_skip_weight_download", default=False)


@contextlib.contextmanager
def weights_from_checkpoint() -> Iterator[None]:
    """Build backbones without downloading pretrained weights (a checkpoint overwrites them)."""
    token = _SKIP_WEIGHT_DOWNLOAD.set(True)
    try:
        yield
    finally:
        _SKIP_WEIGHT_DOWNLOAD.reset(token)


def resolve_norm(norm: str, weights: str | None) -> str:
    """``auto``: frozen statistics for pretrained weights, GroupNorm for a trunk trained from scratch."""
    if norm == "auto":
        return "frozen_batch_norm" if weights is not None else "group_norm"
    return norm


def group_norm(channels: int, max_groups: int = MAX_GROUPS) -> nn.GroupNorm:
    """GroupNorm with gcd(max_groups, C) groups: every channel count of ResNets and EfficientNets
    divides."""
    return nn.GroupNorm(math.gcd(max_groups, channels), channels)


def _norm_layer(norm: str, max_groups: int = MAX_GROUPS) -> Callable[[int], nn.Module]:
    if norm == "group_norm":
        return lambda channels: group_norm(channels, max_groups)
    return FrozenBatchNorm2d


class SmallCNN(nn.Module):
    """Five stride-2 3x3 conv blocks (downsampling 32, like the torchvision backbones), for CPU runs."""

    def __init__(self, norm: str = "group_norm", channels: tuple[int, ...] = SMALL_CNN_CHANNELS) -> None:
        super().__init__()
        make_norm = _norm_layer(norm, SMALL_CNN_GROUPS)
        layers: list[nn.Module] = []
        in_channels = 3
        for out_channels in channels:
            layers += [
                nn.Conv2d(in_channels, out_channels, 3, stride=2, padding=1, bias=False),
                make_norm(out_channels),
                nn.ReLU(inplace=True),
            ]
            in_channels = out_channels
        self.layers = nn.Sequential(*layers)
        self.out_channels = in_channels

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        return self.layers(image)  # (B, C, H/32, W/32)


class TorchvisionBackbone(nn.Module):
    """The convolutional trunk of a torchvision ResNet or EfficientNet."""

    def __init__(self, name: str, weights: str | None, norm: str) -> None:
        super().__init__()
        if _SKIP_WEIGHT_DOWNLOAD.get():
            weights = None
        try:
            model = getattr(torchvision.models, name)(weights=weights, norm_layer=_norm_layer(norm))
        except (OSError, RuntimeError) as error:  # URLError is an OSError: offline, no cached file
            raise ValueError(
                f"pretrained_backbone_weights={weights!r} for {name} could not be loaded ({error}); put "
                "the file in the torch hub cache, or pass --policy.pretrained_backbone_weights=null to "
                "train the trunk from scratch (GroupNorm)."
            ) from error
        if name.startswith("resnet"):
            self.trunk = IntermediateLayerGetter(model, return_layers={"layer4": "feature_map"})
            self.out_channels = model.fc.in_features
        else:  # EfficientNet: `features` ends with the 1x1 conv to 1280 channels (B0)
            self.trunk = model.features
            self.out_channels = model.classifier[-1].in_features

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        out = self.trunk(image)
        return out["feature_map"] if isinstance(out, dict) else out  # (B, C, h, w)


def build_backbone(name: str, weights: str | None, norm: str = "auto") -> nn.Module:
    """Backbone by name with the resolved normalisation; the module has ``out_channels``."""
    norm = resolve_norm(norm, weights)
    if name == "small_cnn":
        if weights is not None:
            raise ValueError(
                f"pretrained_backbone_weights={weights!r}: small_cnn has no pretrained weights; pass "
                "--policy.pretrained_backbone_weights=null."
            )
        return SmallCNN(norm)
    return TorchvisionBackbone(name, weights, norm)
