"""Vision backbones: image (B, 3, H, W) -> feature map (B, C, h, w).

All normalisation layers are frozen (FrozenBatchNorm2d, as LeRobot's ACT) or batch-independent
(GroupNorm): a frame's feature then does not depend on the batch it was encoded in, which keeps
training, the feature cache and inference consistent.
"""

import torch
import torchvision
from torch import nn
from torchvision.models._utils import IntermediateLayerGetter
from torchvision.ops.misc import FrozenBatchNorm2d

SMALL_CNN_CHANNELS = (32, 64, 128, 192, 256)


class SmallCNN(nn.Module):
    """Five stride-2 3x3 conv blocks (downsampling 32, like the torchvision backbones), for CPU runs."""

    def __init__(self, channels: tuple[int, ...] = SMALL_CNN_CHANNELS) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        in_channels = 3
        for out_channels in channels:
            layers += [
                nn.Conv2d(in_channels, out_channels, 3, stride=2, padding=1, bias=False),
                nn.GroupNorm(8, out_channels),
                nn.ReLU(inplace=True),
            ]
            in_channels = out_channels
        self.layers = nn.Sequential(*layers)
        self.out_channels = in_channels

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        return self.layers(image)  # (B, C, H/32, W/32)


class TorchvisionBackbone(nn.Module):
    """The convolutional trunk of a torchvision ResNet or EfficientNet."""

    def __init__(self, name: str, weights: str | None) -> None:
        super().__init__()
        model = getattr(torchvision.models, name)(weights=weights, norm_layer=FrozenBatchNorm2d)
        if name.startswith("resnet"):
            self.trunk = IntermediateLayerGetter(model, return_layers={"layer4": "feature_map"})
            self.out_channels = model.fc.in_features
        else:  # EfficientNet: `features` ends with the 1x1 conv to 1280 channels (B0)
            self.trunk = model.features
            self.out_channels = model.classifier[-1].in_features

    def forward(self, image: torch.Tensor) -> torch.Tensor:
        out = self.trunk(image)
        return out["feature_map"] if isinstance(out, dict) else out  # (B, C, h, w)


def build_backbone(name: str, weights: str | None) -> nn.Module:
    """Backbone by name; the module has an ``out_channels`` attribute."""
    if name == "small_cnn":
        if weights is not None:
            raise ValueError(f"pretrained_backbone_weights={weights!r}: small_cnn has no pretrained weights.")
        return SmallCNN()
    return TorchvisionBackbone(name, weights)
