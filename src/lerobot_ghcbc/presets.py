"""Named sets of `--policy.*` overrides for `lerobot-train`, so scripts and docs share one copy.

    lerobot-train --policy.type=ghcbc $(python -m lerobot_ghcbc.presets cpu) ...
    lerobot-train --policy.type=act   $(python -m lerobot_ghcbc.presets act_cpu) ...

- ``paper``: nothing to override; GHCBCConfig's defaults are the paper's Table 3.
- ``cpu``: GHCBC small enough to train in well under an hour on a 2-core CPU
  (``configuration_ghcbc.CPU_PRESET``: small CNN, d_model 256, shallower transformers, cached
  history features). See docs/policy.md for timings.
- ``cpu_resnet18``: the same with ResNet-18, ACT's backbone.
- ``act_cpu``: LeRobot's ACT with the width, depth, chunk and temporal ensembling of ``cpu`` and
  ResNet-18 (ACT takes only ResNets): compare it with ``cpu_resnet18`` to isolate GHCBC's
  constraints from model size.
- ``act_paper``: ACT at the paper's sizes (chunk 20, temporal ensembling m = 0.01, 7 decoder layers).
- ``tiny``: smoke tests only (seconds per step); not meant to learn anything.
"""

from __future__ import annotations

import argparse
import sys

from lerobot_ghcbc.policy.configuration_ghcbc import CPU_PRESET

PRESETS: dict[str, dict[str, object]] = {
    "paper": {},
    "cpu": dict(CPU_PRESET),
    # The CPU preset with ACT's backbone: for side-by-side comparisons that hold the backbone equal.
    "cpu_resnet18": {**CPU_PRESET, "vision_backbone": "resnet18"},
    "act_cpu": {
        "vision_backbone": "resnet18",
        "pretrained_backbone_weights": None,
        "dim_model": 256,
        "n_heads": 8,
        "dim_feedforward": 1024,
        "n_encoder_layers": 2,
        "n_decoder_layers": 2,
        "n_vae_encoder_layers": 2,
        "chunk_size": 20,
        "n_action_steps": 1,
        "temporal_ensemble_coeff": 0.01,
        "optimizer_lr": CPU_PRESET.get("optimizer_lr", 1e-5),
        "optimizer_lr_backbone": CPU_PRESET.get("optimizer_lr_backbone", 1e-5),
    },
    "act_paper": {
        # ACT at the paper's Table 3 sizes where ACT has the knob (it only takes ResNet backbones).
        "pretrained_backbone_weights": None,
        "n_encoder_layers": 4,
        "n_decoder_layers": 7,
        "dim_feedforward": 3200,
        "chunk_size": 20,
        "n_action_steps": 1,
        "temporal_ensemble_coeff": 0.01,
    },
    "tiny": {
        "vision_backbone": "small_cnn",
        "dim_model": 32,
        "n_heads": 2,
        "dim_feedforward": 64,
        "n_encoder_layers": 1,
        "n_decoder_layers": 1,
        "n_latent_encoder_layers": 1,
        "history_length": 4,
        "chunk_size": 4,
        "history_vision_mode": "cached",
    },
}


def _fmt(value: object) -> str:
    return "null" if value is None else str(value)


def as_cli_flags(name: str) -> list[str]:
    """The preset as `--policy.<field>=<value>` flags (draccus syntax)."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; choose one of {sorted(PRESETS)}")
    return [f"--policy.{k}={_fmt(v)}" for k, v in PRESETS[name].items()]


def main(argv: list[str] | None = None) -> int:
    """Print the preset's flags on one line; a bad name is an argparse error naming the choices."""
    p = argparse.ArgumentParser(
        prog="python -m lerobot_ghcbc.presets",
        description="Print a named set of --policy.* flags for lerobot-train.",
    )
    p.add_argument("preset", choices=list(PRESETS), help="the preset's name")
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    print(" ".join(as_cli_flags(args.preset)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
