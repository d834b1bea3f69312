"""Is the history used? Per-dimension KL of GHCBC's HC latent to its prior, per checkpoint.

    python -m experiments.diagnostics.latent_usage --run outputs/recipe/A_small_cnn --root data/push_button_ee_pose

For every checkpoint of a lerobot-train run, the posterior N(mu, sigma) of the HCBC encoder is
computed on the same fixed dataset samples (with their real history windows), and the batch-mean
KL(N(mu, sigma) || N(0, I)) is reported per latent dimension. A dimension below 0.01 nats carries
nothing about its input; when every dimension is there, the HC token is the same for every
history and the HCBC branch only adds noise (posterior collapse). Writes <run>/latent_usage.json
(or --output); run again on a run that has gone on training, it measures only the checkpoints
that file lacks.
Beside the KL, what the decoder makes of z on the same samples (normalised action units, real
future steps only): the L1 error of the predicted chunk against the demos' with z = mu and with
z = 0, and the mean change of the chunk between the two. Active dimensions with no change mean the
decoder ignores the history. The same two figures for z ~ N(mu, sigma), as the policy acts by
default (``latent_sample_at_inference``): a change there with none at z = mu is sigma's noise, not
the history.
The behavioural check beside it: evaluate the checkpoint again with
`--policy.latent_prior_at_inference=true` (z = 0) and compare the success rates.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import torch

ACTIVE_NATS = 0.01
BATCH = 64  # samples per forward
_L1_KEYS = (
    "l1_encoder_z", "l1_zero_z", "action_change", "l1_sampled_z", "action_change_sampled",
    "l1_shuffled_history", "action_change_shuffled",
)  # fmt: skip
_HISTORY_KEYS = ("history_actions", "history_valid", "history_vision", "history_vision_valid")


def latent_usage(model_dir: Path, root: Path, n_samples: int, seed: int) -> dict[str, Any]:
    """{"kl_per_dim", "l1_encoder_z", "l1_zero_z", "action_change", "l1_sampled_z",
    "action_change_sampled", "l1_shuffled_history", "action_change_shuffled"} of one checkpoint
    (encoder z: z = mu; sampled: z ~ N(mu, sigma); shuffled: z = mu of another sample's history,
    the control for z = 0, which a latent trained away from the prior has never seen)."""
    from lerobot.datasets.factory import resolve_delta_timestamps
    from lerobot.datasets.lerobot_dataset import LeRobotDataset, LeRobotDatasetMetadata
    from lerobot.policies.factory import make_pre_post_processors

    from lerobot_ghcbc.datasets.video import best_video_backend
    from lerobot_ghcbc.policy.inputs import training_inputs
    from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy

    policy = GHCBCPolicy.from_pretrained(model_dir).eval()
    if not policy.config.uses_history:
        raise ValueError(f"{model_dir}: latent={policy.config.latent!r} has no HC latent to inspect.")
    repo_id = f"local/{root.name}"
    meta = LeRobotDatasetMetadata(repo_id, root=root)
    # Exact windows, whatever mode trained it: the question is what the encoder makes of real history.
    policy.config.history_vision_mode = "exact"
    policy.feature_cache = None
    deltas = resolve_delta_timestamps(policy.config, meta)
    dataset = LeRobotDataset(repo_id, root=root, delta_timestamps=deltas, video_backend=best_video_backend())
    pre, _ = make_pre_post_processors(policy.config, pretrained_path=str(model_dir))
    index = torch.randperm(len(dataset), generator=torch.Generator().manual_seed(seed))[:n_samples]
    config = policy.config
    model = policy.inference_model  # the weights that act: the average when ema_decay > 0
    kl_sum, sums, count = 0.0, dict.fromkeys(_L1_KEYS, 0.0), 0.0
    # In batches of BATCH samples: the exact history runs the trunk on every past frame, ~20 GB for
    # 256 samples at once. The first batch draws the z one forward drew before batching, so readings
    # of up to BATCH samples (the default) are unchanged.
    for start in range(0, len(index), BATCH):
        batch = pre(torch.utils.data.default_collate([dataset[int(i)] for i in index[start : start + BATCH]]))
        config.latent_sample_at_inference = False  # z = mu: the encoder's own reading of the history
        config.latent_prior_at_inference = False
        with torch.no_grad():
            inputs, _ = training_inputs(config, model, batch, None, 0, False)
            chunk_mu, (mu, log_sigma_x2) = model(inputs)
            # z ~ N(mu, sigma), as the policy acts by default: sigma's noise moves the chunk too, even
            # where mu says nothing about the history.
            config.latent_sample_at_inference = True
            torch.manual_seed(seed + start)
            chunk_sampled, _ = model(inputs)
            config.latent_prior_at_inference = True
            chunk_zero, _ = model(inputs)
            # Each sample's current step with its neighbour's history (random frames, mostly another
            # episode): a z of the kind the decoder was trained on, carrying the wrong history.
            config.latent_sample_at_inference = config.latent_prior_at_inference = False
            shuffled = {k: v.roll(1, 0) if k in _HISTORY_KEYS else v for k, v in inputs.items()}
            chunk_shuffled, _ = model(shuffled)
        kl_sum = kl_sum + (-0.5 * (1 + log_sigma_x2 - mu.pow(2) - log_sigma_x2.exp())).sum(0)
        valid = ~inputs["future_is_pad"].unsqueeze(-1)  # (B, chunk, 1)
        target = inputs["future_actions"]
        differences = {
            "l1_encoder_z": chunk_mu - target,
            "l1_zero_z": chunk_zero - target,
            "action_change": chunk_mu - chunk_zero,
            "l1_sampled_z": chunk_sampled - target,
            "action_change_sampled": chunk_sampled - chunk_zero,
            "l1_shuffled_history": chunk_shuffled - target,
            "action_change_shuffled": chunk_mu - chunk_shuffled,
        }
        for key, x in differences.items():
            sums[key] += float((x.abs() * valid).sum())
        count += float(valid.sum()) * target.shape[-1]
    kl = kl_sum / len(index)
    return {
        "kl_per_dim": [round(float(v), 5) for v in kl],
        **{k: round(v / count, 5) for k, v in sums.items()},
    }


def earlier_rows(out: Path, a: argparse.Namespace, p: argparse.ArgumentParser) -> list[dict[str, Any]]:
    """The checkpoints `out` already holds, if it was measured the same way (else a one-line error)."""
    if not out.is_file():
        return []
    before = json.loads(out.read_text())
    asked = {"root": str(a.root), "samples": a.samples, "seed": a.seed}
    if differs := {k: before.get(k) for k, v in asked.items() if before.get(k) != v}:
        p.error(f"--output {out} was measured with {differs}, not {asked}; pass another --output")
    return before["checkpoints"]


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", type=Path, required=True, help="a lerobot-train output_dir")
    p.add_argument(
        "--root", type=Path, required=True, help="the dataset it was trained on, or held-out demos"
    )
    p.add_argument("--samples", type=int, default=64)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--steps", type=int, nargs="+", default=None, help="only these checkpoints (default: all)")
    p.add_argument("--output", type=Path, default=None, help="default: <run>/latent_usage.json")
    a = p.parse_args(argv)
    ckpts = sorted(d for d in (a.run / "checkpoints").glob("[0-9]*") if (d / "pretrained_model").is_dir())
    if not ckpts:
        p.error(
            f"--run {a.run}: no checkpoints/<step>/pretrained_model inside; pass a lerobot-train output_dir"
        )
    if a.steps is not None:
        if missing := sorted(set(a.steps) - {int(d.name) for d in ckpts}):
            p.error(
                f"--steps {missing}: no such checkpoints in {a.run}; it has {[int(d.name) for d in ckpts]}"
            )
        ckpts = [d for d in ckpts if int(d.name) in a.steps]
    out = a.output or a.run / "latent_usage.json"
    # Checkpoints measured before a reading was added are measured again, whole.
    rows = [r for r in earlier_rows(out, a, p) if all(k in r for k in _L1_KEYS)]
    done = {r["step"] for r in rows}
    for ckpt in [c for c in ckpts if int(c.name) not in done]:
        usage = latent_usage(ckpt / "pretrained_model", a.root, a.samples, a.seed)
        kl = usage["kl_per_dim"]
        rows.append({"step": int(ckpt.name), "kl_total": round(sum(kl), 4),
                     "active_dims": sum(v > ACTIVE_NATS for v in kl), **usage})  # fmt: skip
        print(
            f"step {int(ckpt.name):>6}: KL {sum(kl):.4f} nats, {rows[-1]['active_dims']} active dims; "
            f"L1 {usage['l1_encoder_z']:.4f} with z, {usage['l1_zero_z']:.4f} with z = 0, "
            f"change {usage['action_change']:.4f}; sampled z: L1 {usage['l1_sampled_z']:.4f}, "
            f"change {usage['action_change_sampled']:.4f}; another sample's history: L1 "
            f"{usage['l1_shuffled_history']:.4f}, change {usage['action_change_shuffled']:.4f}"
        )
    rows.sort(key=lambda r: r["step"])
    out.parent.mkdir(parents=True, exist_ok=True)
    report = {
        "run": str(a.run),
        "root": str(a.root),  # the samples' dataset: the training demos, or held-out ones
        "samples": a.samples,
        "seed": a.seed,
        "active_threshold_nats": ACTIVE_NATS,
        "checkpoints": rows,
    }
    out.with_suffix(".partial").write_text(json.dumps(report, indent=1) + "\n")
    out.with_suffix(".partial").replace(out)  # whole or not at all
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
