"""What `torch.compile` buys a GHCBC training step on this CPU: eager against compiled, side by side.

    MUJOCO_GL=egl python -m benchmarks.compile_cost [--root DATA] [--steps 8] [--rounds 5]

One process builds the policy (GHCBC's `cpu` preset, through LeRobot's `make_policy`, batches from
a real LeRobotDataset kept in memory, as `policy_cost.py` does) and a copy of it whose trunk and
core network are compiled (`nn.Module.compile()` on `model.backbone` and `model`, inductor's
default mode). Both take forward + backward + AdamW steps on the same batches in alternating
blocks, so load on the machine hits both alike; the compiled copy's first pass (the compilation)
is timed apart. Writes results/compile_cost.json; issue 33 adopts a throughput lever at >= 1.3x.
Without --root it records a 10-episode sort dataset under outputs/bench/ on first use.
"""

from __future__ import annotations

import argparse
import copy
import datetime as dt
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import torch

from benchmarks.policy_cost import build_policy, train_step
from benchmarks.run_all import REPO, ensure_dataset, write_json

ADOPT_AT = 1.3  # issue 33 item 1: a lever is adopted when it buys this much per CPU-hour


def block_ms(policy, optim, batches: list[dict]) -> float:
    """Median ms per training step over one pass of `batches`."""
    return 1000 * statistics.median(train_step(policy, optim, batch) for batch in batches)


def measure(root: Path, repo_id: str, preset: str, batch_size: int, steps: int, rounds: int) -> dict:
    from lerobot_ghcbc.presets import PRESETS

    torch.manual_seed(0)
    _, dataset, eager, pre, _ = build_policy("ghcbc", dict(PRESETS[preset]), root, repo_id)
    loader = torch.utils.data.DataLoader(dataset, batch_size=batch_size, shuffle=True, num_workers=0)
    it = iter(loader)
    batches = [pre(next(it)) for _ in range(steps)]
    compiled = copy.deepcopy(eager)
    compiled.model.backbone.compile()
    compiled.model.compile()
    policies = {"eager": eager, "compiled": compiled}
    optims = {name: torch.optim.AdamW(p.get_optim_params(), lr=1e-5) for name, p in policies.items()}
    for p in policies.values():
        p.train()
    t0 = time.perf_counter()
    block_ms(compiled, optims["compiled"], batches)  # compiles; fills the feature cache
    compile_s = time.perf_counter() - t0
    block_ms(eager, optims["eager"], batches)  # the same cache warm-up for the eager copy
    times: dict[str, list[float]] = {name: [] for name in policies}
    for _ in range(rounds):
        for name, p in policies.items():
            times[name].append(block_ms(p, optims[name], batches))
    eager_ms, compiled_ms = (statistics.median(times[n]) for n in policies)
    return {
        "eager_ms_per_step": round(eager_ms, 1),
        "compiled_ms_per_step": round(compiled_ms, 1),
        "speedup": round(eager_ms / compiled_ms, 3),
        "first_compiled_pass_s": round(compile_s, 1),
        "blocks_ms": {n: [round(t, 1) for t in ts] for n, ts in times.items()},
    }


def add_block_args(p: argparse.ArgumentParser) -> None:
    """The options every alternating-blocks benchmark takes (this one, frozen_trunk_cost.py)."""
    p.add_argument("--root", type=Path, help="a GHCBC-annotated LeRobotDataset (default: record one)")
    p.add_argument("--repo-id", default="local/bench")
    p.add_argument("--batch-size", type=int, default=8)
    p.add_argument("--steps", type=int, default=8, help="training steps per timed block")
    p.add_argument("--rounds", type=int, default=5, help="alternating blocks per variant")
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1)


def block_setup(p: argparse.ArgumentParser, a: argparse.Namespace) -> Path:
    """Check the block options, set the thread count; the dataset root (recorded on first use)."""
    for name in ("batch_size", "steps", "rounds", "threads"):
        if getattr(a, name) < 1:
            p.error(f"--{name.replace('_', '-')}={getattr(a, name)} must be >= 1")
    torch.set_num_threads(a.threads)
    if a.root:
        return a.root.resolve()
    root = REPO / "outputs" / "bench" / "sort_video"
    ensure_dataset(root, "video", 10)
    return root


def block_report(module: str, argv: list[str] | None, root: Path, a: argparse.Namespace) -> dict:
    """What every alternating-blocks report says of how it was measured."""
    return {
        "command": " ".join(
            [f"python -m benchmarks.{module}", *(argv if argv is not None else sys.argv[1:])]
        ),
        "dataset": str(root.relative_to(REPO)) if root.is_relative_to(REPO) else root.name,
        "torch": torch.__version__,
        "threads": a.threads,
        "date": dt.datetime.now().isoformat(timespec="minutes"),
        "hardware": f"{os.cpu_count()} CPU cores ({platform.processor() or platform.machine()}), no GPU",
        "steps_per_block": a.steps,
        "rounds": a.rounds,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_block_args(p)
    p.add_argument("--preset", default="cpu")
    p.add_argument("--out", type=Path, default=REPO / "results" / "compile_cost.json")
    a = p.parse_args(argv)
    root = block_setup(p, a)
    start = time.time()
    result = measure(root, a.repo_id, a.preset, a.batch_size, a.steps, a.rounds)
    report = {
        "what": f"GHCBC {a.preset} preset, forward + backward + AdamW, batch {a.batch_size}, eager against "
        "torch.compile (trunk and core network), alternating blocks in one process",
        **block_report("compile_cost", argv, root, a),
        **result,
        "adopt": result["speedup"] >= ADOPT_AT,
        "minutes": round((time.time() - start) / 60, 1),
    }
    write_json(a.out, report)  # whole or not at all
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
