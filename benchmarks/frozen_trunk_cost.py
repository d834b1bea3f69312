"""What a frozen trunk (``--policy.freeze_backbone=true``, a two-stage recipe's second stage) buys a
GHCBC training step on this CPU: the full step against the step without the trunk's backward.

    MUJOCO_GL=egl python -m benchmarks.frozen_trunk_cost [--root DATA] [--norm NORM] [--steps 8] [--rounds 5]

One process builds the policy (GHCBC's `cpu` preset, through LeRobot's `make_policy`, batches from a
real LeRobotDataset kept in memory) and a copy of it with the trunk frozen; both take forward +
backward + AdamW steps on the same batches in alternating blocks (as `compile_cost.py`), so load on
the machine hits both alike. Writes results/frozen_trunk_cost.json; issue 33 adopts a throughput
lever at >= 1.3x learning per CPU-hour, which the speed alone does not decide: what the frozen
stage learns is measured by training it (docs/experiments.md).
"""

from __future__ import annotations

import argparse
import copy
import json
import statistics
import time
from pathlib import Path

import torch

from benchmarks.compile_cost import ADOPT_AT, add_block_args, block_ms, block_report, block_setup
from benchmarks.policy_cost import build_policy
from benchmarks.run_all import REPO, write_json


def measure(root: Path, repo_id: str, overrides: dict, batch_size: int, steps: int, rounds: int) -> dict:
    torch.manual_seed(0)
    _, dataset, full, pre, _ = build_policy("ghcbc", overrides, root, repo_id)
    loader = torch.utils.data.DataLoader(dataset, batch_size=batch_size, shuffle=True, num_workers=0)
    it = iter(loader)
    batches = [pre(next(it)) for _ in range(steps)]
    frozen = copy.deepcopy(full)
    frozen.config.freeze_backbone = True  # the copy's own config, shared by its policy and model
    frozen.model.backbone.requires_grad_(False)
    policies = {"full": full, "frozen_trunk": frozen}
    optims = {name: torch.optim.AdamW(p.get_optim_params(), lr=1e-5) for name, p in policies.items()}
    for name, p in policies.items():
        p.train()
        block_ms(p, optims[name], batches)  # warm-up; fills each copy's feature cache
    times: dict[str, list[float]] = {name: [] for name in policies}
    for _ in range(rounds):
        for name, p in policies.items():
            times[name].append(block_ms(p, optims[name], batches))
    full_ms, frozen_ms = (statistics.median(times[n]) for n in policies)
    return {
        "full_ms_per_step": round(full_ms, 1),
        "frozen_trunk_ms_per_step": round(frozen_ms, 1),
        "speedup": round(full_ms / frozen_ms, 3),
        "blocks_ms": {n: [round(t, 1) for t in ts] for n, ts in times.items()},
    }


def main(argv: list[str] | None = None) -> None:
    from lerobot_ghcbc.policy.backbones import BACKBONE_NORMS
    from lerobot_ghcbc.presets import PRESETS

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_block_args(p)
    p.add_argument("--preset", default="cpu", choices=sorted(PRESETS))
    p.add_argument("--norm", choices=BACKBONE_NORMS, help="--policy.backbone_norm (default: the preset's)")
    p.add_argument("--out", type=Path, default=REPO / "results" / "frozen_trunk_cost.json")
    a = p.parse_args(argv)
    root = block_setup(p, a)
    overrides = {**PRESETS[a.preset], **({"backbone_norm": a.norm} if a.norm else {})}
    start = time.time()
    result = measure(root, a.repo_id, overrides, a.batch_size, a.steps, a.rounds)
    report = {
        "what": f"GHCBC {a.preset} preset (backbone_norm {overrides.get('backbone_norm', 'auto')}), forward + "
        f"backward + AdamW, batch {a.batch_size}, the full step against a frozen trunk, alternating blocks "
        "in one process",
        **block_report("frozen_trunk_cost", argv, root, a),
        **result,
        "fast_enough_to_try": result["speedup"] >= ADOPT_AT,
        "minutes": round((time.time() - start) / 60, 1),
    }
    write_json(a.out, report)  # whole or not at all
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
