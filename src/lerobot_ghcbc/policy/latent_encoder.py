"""The latent's encoder output at its CLS token only.

The HCBC latent (mu, log sigma^2) is read off token 0 of LeRobot's ``ACTEncoder`` over
[CLS, k vision features, k actions] (ACT's CVAE encoder reads its CLS token the same way). Every
other token's output of the *last* layer is discarded, so that layer can attend from the CLS
query alone: the same vector for about 1/S of the last layer's cost, every step of training and
of ``select_action``.
"""

from __future__ import annotations

from lerobot.policies.act.modeling_act import ACTEncoder
from torch import Tensor


def cls_output(
    encoder: ACTEncoder, x: Tensor, pos_embed: Tensor | None, key_padding_mask: Tensor | None
) -> Tensor:
    """``encoder(x, pos_embed, key_padding_mask)[0]`` (B, D) for x (S, B, D), computed with the
    last layer's query restricted to token 0 (LeRobot's ACTEncoderLayer block, pre- or post-norm)."""
    *first, last = encoder.layers
    for layer in first:
        x = layer(x, pos_embed=pos_embed, key_padding_mask=key_padding_mask)
    skip = x[:1]
    h = last.norm1(x) if last.pre_norm else x
    q = k = h if pos_embed is None else h + pos_embed
    y = skip + last.dropout1(last.self_attn(q[:1], k, value=h, key_padding_mask=key_padding_mask)[0])
    if last.pre_norm:
        skip, y = y, last.norm2(y)
    else:
        y = skip = last.norm1(y)
    y = skip + last.dropout2(last.linear2(last.dropout(last.activation(last.linear1(y)))))
    if not last.pre_norm:
        y = last.norm2(y)
    return encoder.norm(y)[0]
