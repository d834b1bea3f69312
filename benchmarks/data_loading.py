"""Data loading throughput with GHCBC's history window, as lerobot-train loads it.

LeRobotDataset with the delta timestamps that `GHCBCConfig` asks for (k past frames of every
`observation.*` key, k past + chunk future actions), a shuffled DataLoader, items/s over a fixed
number of batches after the workers have started.

    python benchmarks/data_loading.py --root DATA --workers 0 1 2
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch


def _one_thread(_: int) -> None:
    # torch's default threads stall in permute/stack when the loading process is busy
    # (lerobot-0.6.1 notes); one thread per loading process.
    torch.set_num_threads(1)


def measure(
    root: Path, repo_id: str, num_workers: int, batch_size: int, n_batches: int, overrides: dict
) -> dict:
    from lerobot.datasets.factory import resolve_delta_timestamps
    from lerobot.datasets.lerobot_dataset import LeRobotDataset, LeRobotDatasetMetadata

    from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig

    cfg = GHCBCConfig(device="cpu", push_to_hub=False, **overrides)
    meta = LeRobotDatasetMetadata(repo_id, root=root)
    delta = resolve_delta_timestamps(cfg, meta)
    dataset = LeRobotDataset(repo_id, root=root, delta_timestamps=delta, video_backend="pyav")
    loader = torch.utils.data.DataLoader(
        dataset,
        batch_size=batch_size,
        shuffle=True,
        num_workers=num_workers,
        persistent_workers=num_workers > 0,
        worker_init_fn=_one_thread,
    )
    it = iter(loader)
    next(it)  # worker start-up and first decode are not throughput
    t0 = time.perf_counter()
    for _ in range(n_batches):
        next(it)
    dt = time.perf_counter() - t0
    storage = "video" if meta.video_keys else "png"
    return {
        "storage": storage,
        "num_workers": num_workers,
        "items_per_s": batch_size * n_batches / dt,
        "history_frames": len(cfg.observation_delta_indices or [0]),
        "action_window": len(cfg.action_delta_indices),
        "batch_size": batch_size,
        "batches": n_batches,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--root", type=Path, required=True)
    p.add_argument("--repo-id", default="local/bench")
    p.add_argument("--workers", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--batch-size", type=int, default=8)
    p.add_argument("--batches", type=int, default=10)
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    for w in a.workers:
        print("RESULT " + json.dumps(measure(a.root, a.repo_id, w, a.batch_size, a.batches, {})), flush=True)


if __name__ == "__main__":
    main()
