"""Stage `train`: one `lerobot-train` run per (task, policy), resumed from its last checkpoint."""

from __future__ import annotations

import datetime as dt
import json
import os
import shutil
from pathlib import Path
from typing import Any

from experiments.reproduce.common import (
    DEFAULT_TRAIN_SEED,
    ROWS,
    Args,
    bin_,
    dataset_root,
    last_step,
    launch_record,
    portable,
    presets_for,
    run,
    run_dir_of,
    run_name,
    runs,
    space_of,
    train_log,
)
from experiments.reproduce.results import write_atomic
from lerobot_ghcbc.presets import as_cli_flags, matching_schedule_flags


def policy_flags(a: Args, pol: str) -> list[str]:
    if a.init_from is not None:  # LeRobot's fine-tuning path: the checkpoint's config and weights
        return [f"--policy.path={a.init_from}", *(f"--policy.{kv}" for kv in a.policy_flag)]
    ghcbc_preset, act_preset = presets_for(a.preset)
    if pol == "act":  # with GHCBC's optimiser and schedule: ACT's preset keeps the rate constant
        flags = ["--policy.type=act", *as_cli_flags(act_preset), *matching_schedule_flags(ghcbc_preset)]
    else:
        flags = ["--policy.type=ghcbc", *as_cli_flags(ghcbc_preset)]
        flags += [f"--policy.{k}={v}" for k, v in ROWS[pol].items()]
    flags += [f"--policy.{kv}" for kv in a.policy_flag]  # last, so they override the preset and row
    if a.pretrained_weights == "none":  # offline machines: no ImageNet download, for both policies
        flags = [f for f in flags if not f.startswith("--policy.pretrained_backbone_weights=")]
        flags.append("--policy.pretrained_backbone_weights=null")
    return flags


def train_command(a: Args, task: str, pol: str, seed: int = DEFAULT_TRAIN_SEED) -> list[str]:
    out = run_dir_of(a, task, pol, seed)
    root = dataset_root(a, task, space_of(pol))
    return [
        bin_("lerobot-train"),
        f"--dataset.repo_id=local/{root.name}",
        f"--dataset.root={root}",
        f"--dataset.video_backend={a.video_backend}",
        *policy_flags(a, pol),
        f"--output_dir={out}",
        f"--steps={a.steps}",
        f"--batch_size={a.batch_size}",
        f"--save_freq={a.save_freq}",
        f"--num_workers={a.num_workers}",
        "--log_freq=50",
        f"--policy.device={a.device}",
        "--policy.push_to_hub=false",
        "--wandb.enable=false",
        f"--seed={seed}",
        f"--job_name={task}_{run_name(pol, seed)}",
        *(f"--{kv}" for kv in a.train_flag),  # last: an experiment's lerobot-train overrides
    ]


def resume_command(a: Args, run_dir: Path) -> list[str]:
    """LeRobot continues the step count, optimiser and scheduler; the device, decoder and
    checkpoint schedule follow this machine and the new --steps (CLI overrides the saved config)."""
    cfg = run_dir / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    return [
        bin_("lerobot-train"),
        f"--config_path={cfg}",
        "--resume=true",
        f"--steps={a.steps}",
        f"--save_freq={a.save_freq}",
        f"--policy.device={a.device}",
        f"--dataset.video_backend={a.video_backend}",
    ]


def hardware(device: str) -> str:
    cores = f"{os.cpu_count()} CPU cores"
    if device == "cuda":
        import torch

        return f"{cores}, {torch.cuda.get_device_name(0)}"
    return f"{cores}, {'Apple GPU (mps)' if device == 'mps' else 'no GPU'}"


def record_launch(a: Args, run_dir: Path, cmd: list[str], fresh: bool) -> None:
    path = launch_record(run_dir)
    rec: dict[str, Any] = json.loads(path.read_text()) if path.exists() and not fresh else {}
    if fresh:
        ghcbc_preset, act_preset = presets_for(a.preset)
        rec = {
            "command": portable(cmd),
            "preset": a.preset,
            "policy_preset": act_preset if run_dir.name.split("_seed")[0] == "act" else ghcbc_preset,
            "pretrained_weights": a.pretrained_weights,
            "sessions": [],
        }
    rec.setdefault("sessions", []).append(
        {
            "started": dt.datetime.now().isoformat(timespec="seconds"),
            "command": portable(cmd),
            "device": a.device,
            "hardware": hardware(a.device),
        }
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(rec, indent=2) + "\n")


def stage_train(a: Args) -> None:
    for task, pol, seed in runs(a):
        out = run_dir_of(a, task, pol, seed)
        done = last_step(out)
        if done is not None and done >= a.steps:
            print(f"[train] {out} finished at step {done}, skipping")
            continue
        fresh = done is None
        cmd = train_command(a, task, pol, seed) if fresh else resume_command(a, out)
        if fresh and out.exists() and not a.dry_run:
            shutil.rmtree(out)  # started but never checkpointed: nothing to resume from
        if not a.dry_run:
            record_launch(a, out, cmd, fresh)
        run(cmd, a.dry_run, log=train_log(out))
