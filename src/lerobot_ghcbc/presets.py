"""Named sets of `--policy.*` overrides for `lerobot-train`, so scripts and docs share one copy.

    lerobot-train --policy.type=ghcbc $(python -m lerobot_ghcbc.presets cpu) ...
    lerobot-train --policy.type=act   $(python -m lerobot_ghcbc.presets act_cpu --schedule-like cpu) ...

- ``paper``: nothing to override; GHCBCConfig's defaults are the paper's Table 3.
- ``cpu``: the CPU recipe found by measurement (``CPU_PRESET``, results/recipe.json): ResNet-18
  trained from scratch with GroupNorm, d_model 256, shallower transformers, cached history
  features, lr 1e-4 with a cosine decay over the run. ``cpu_resnet18`` is its earlier name.
- ``cpu_quick``: ``cpu`` with 64 x 80 images (0.57-0.84 x the time per step), the quickstart's 600-step
  recipe; lower resolution than the comparison's, so not for results.
- ``cpu_small_cnn``: the same with a small CNN, cheaper per step but slower to learn.
- ``act_cpu``: LeRobot's ACT with the width, depth, chunk and temporal ensembling of ``cpu`` and
  ResNet-18 (ACT takes only ResNets): compare it with ``cpu`` to isolate GHCBC's
  constraints from model size.
- ``act_paper``: ACT at the paper's sizes (chunk 20, temporal ensembling m = 0.01, 7 decoder layers)
  with LeRobot's default ImageNet ResNet-18 weights (add ``--policy.pretrained_backbone_weights=null``
  offline).
- ``tiny``: smoke tests only (seconds per step); not meant to learn anything.
"""

from __future__ import annotations

import argparse
import sys

# The one table: every preset is built from these pieces, so a size lives in one place and GHCBC
# and ACT at "the same sizes" cannot drift apart.
CPU_TRANSFORMER: dict[str, object] = {  # width and depth of both policies' transformers on a CPU
    "dim_model": 256,
    "n_heads": 8,
    "dim_feedforward": 1024,
    "n_encoder_layers": 2,
    "n_decoder_layers": 2,
}
CPU_OPTIMISER: dict[str, object] = {"optimizer_lr": 1e-4, "optimizer_lr_backbone": 1e-4}
# ACT's chunking at the paper's values (GHCBC's defaults already are).
PAPER_CHUNKING: dict[str, object] = {"chunk_size": 20, "n_action_steps": 1, "temporal_ensemble_coeff": 0.01}
FROM_SCRATCH: dict[str, object] = {"pretrained_backbone_weights": None}  # offline: no ImageNet download

# The CPU recipe (experiments/sweeps/recipe_sweep.py, results/recipe.json): ResNet-18 trained from scratch
# with GroupNorm at 120 x 160 learnt push_button fastest per CPU-minute of every variant measured;
# the cosine schedule (LeRobot's, scaled to the run) steadied the last checkpoints.
CPU_PRESET: dict[str, object] = {
    "vision_backbone": "resnet18",
    **FROM_SCRATCH,
    **CPU_TRANSFORMER,
    "n_latent_encoder_layers": CPU_TRANSFORMER["n_encoder_layers"],
    "history_vision_mode": "cached",
    **CPU_OPTIMISER,
    "scheduler": "cosine",
}

PRESETS: dict[str, dict[str, object]] = {
    "paper": {},
    "cpu": dict(CPU_PRESET),
    # Earlier name of the same preset, kept so existing commands and results stay valid.
    "cpu_resnet18": dict(CPU_PRESET),
    # The quickstart's: 600 steps of it learnt push_button to >= 80 % on three training seeds
    # (recipe sweep variant W, results/recipe.json) in what ~380 steps of `cpu` cost.
    "cpu_quick": {**CPU_PRESET, "resize_shape": (64, 80)},
    # The first CPU preset: a small CNN (GroupNorm) is cheaper per step but learnt far slower.
    "cpu_small_cnn": {**CPU_PRESET, "vision_backbone": "small_cnn"},
    "act_cpu": {
        "vision_backbone": "resnet18",
        **FROM_SCRATCH,
        **CPU_TRANSFORMER,
        "n_vae_encoder_layers": CPU_TRANSFORMER["n_encoder_layers"],
        **PAPER_CHUNKING,
        **CPU_OPTIMISER,
    },
    # ACT at the paper's Table 3 sizes where ACT has the knob (it takes only ResNets), with LeRobot
    # ACT's own default of ImageNet weights, as GHCBC's paper default has them.
    "act_paper": {"n_encoder_layers": 4, "n_decoder_layers": 7, "dim_feedforward": 3200, **PAPER_CHUNKING},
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
    if isinstance(value, tuple | list):  # draccus reads a sequence as [a,b]: no space, one shell word
        return "[" + ",".join(map(_fmt, value)) + "]"
    return "null" if value is None else str(value)


def as_cli_flags(name: str) -> list[str]:
    """The preset as `--policy.<field>=<value>` flags (draccus syntax)."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset {name!r}; choose one of {sorted(PRESETS)}")
    return [f"--policy.{k}={_fmt(v)}" for k, v in PRESETS[name].items()]


def matching_schedule_flags(preset: str) -> list[str]:
    """`lerobot-train` flags that give another policy (LeRobot's ACT) the optimiser and learning-rate
    schedule GHCBC trains with under ``preset``: ACT's own preset has a constant rate, so a
    comparison at equal steps would otherwise also compare schedules. Read off GHCBCConfig's own
    presets, so the two cannot drift apart."""
    import dataclasses

    from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig

    known = {f.name for f in dataclasses.fields(GHCBCConfig)}
    if unknown := sorted(set(PRESETS[preset]) - known):
        raise ValueError(f"preset={preset!r} is not a GHCBC preset ({unknown} are not GHCBCConfig fields)")
    config = GHCBCConfig(**PRESETS[preset])
    scheduler = config.get_scheduler_preset()
    if scheduler is None:  # constant rate: ACT's own preset (AdamW at its optimizer_lr) already matches
        return []
    flags = ["--use_policy_training_preset=false"]
    for group, cfg in (("optimizer", config.get_optimizer_preset()), ("scheduler", scheduler)):
        flags.append(f"--{group}.type={cfg.type}")
        for f in dataclasses.fields(cfg):  # required fields and those off the class default
            value = getattr(cfg, f.name)
            if f.default is dataclasses.MISSING or value != f.default:
                flags.append(f"--{group}.{f.name}={_fmt(value)}")
    return flags


def main(argv: list[str] | None = None) -> int:
    """Print the preset's flags on one line; a bad name is an argparse error naming the choices."""
    p = argparse.ArgumentParser(
        prog="python -m lerobot_ghcbc.presets",
        description="Print a named set of --policy.* flags for lerobot-train.",
    )
    p.add_argument("preset", choices=list(PRESETS), help="the preset's name")
    p.add_argument(
        "--schedule-like",
        choices=[name for name in PRESETS if not name.startswith("act_")],
        help="also print the optimiser and learning-rate schedule flags GHCBC trains with under this "
        "preset (for LeRobot's ACT: `act_cpu --schedule-like cpu`)",
    )
    args = p.parse_args(sys.argv[1:] if argv is None else argv)
    extra = matching_schedule_flags(args.schedule_like) if args.schedule_like else []
    print(" ".join([*as_cli_flags(args.preset), *extra]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
