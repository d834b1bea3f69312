"""The CLS-only last layer gives LeRobot's ACTEncoder output at token 0."""

from __future__ import annotations

import pytest
import torch
from lerobot.policies.act.modeling_act import ACTEncoder

from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.latent_encoder import cls_output


@pytest.mark.parametrize("pre_norm", [False, True])
@pytest.mark.parametrize("layers", [1, 2, 3])
def test_cls_output_equals_the_full_encoder_at_token_0(pre_norm: bool, layers: int) -> None:
    torch.manual_seed(0)
    config = GHCBCConfig(
        dim_model=32, n_heads=4, dim_feedforward=64, n_latent_encoder_layers=layers, pre_norm=pre_norm
    )
    encoder = ACTEncoder(config, is_vae_encoder=True).eval()
    for module in encoder.modules():  # LayerNorms start at 1 / 0: make norm1 and norm2 distinguishable
        if isinstance(module, torch.nn.LayerNorm):
            module.weight.data.uniform_(0.5, 1.5)
            module.bias.data.normal_()
    assert len(encoder.layers) == layers
    seq, batch = 9, 3
    x, pos = torch.randn(seq, batch, 32), torch.randn(seq, 1, 32)
    padding = torch.zeros(batch, seq, dtype=torch.bool)
    padding[1, 5:] = True  # a short history
    padding[2, 1:] = True  # CLS alone
    with torch.no_grad():
        full = encoder(x, pos_embed=pos, key_padding_mask=padding)[0]
        fast = cls_output(encoder, x, pos, padding)
        unmasked = cls_output(encoder, x, pos, None)
    assert fast.shape == (batch, 32)
    torch.testing.assert_close(fast, full, atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(unmasked[0], fast[0])  # nothing masked in sample 0
    assert not torch.allclose(unmasked[1:], fast[1:], atol=1e-3)  # the mask is honoured


def test_encoders_need_a_layer() -> None:
    with pytest.raises(GHCBCConfigError, match="n_latent_encoder_layers=0 must be >= 1"):  # see errors.py
        GHCBCConfig(n_latent_encoder_layers=0)
