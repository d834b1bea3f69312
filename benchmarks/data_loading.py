"""Data loading throughput of GHCBC's windows, as lerobot-train loads them.

LeRobotDataset with the delta timestamps that `GHCBCConfig` asks for, per history mode: "exact"
loads k past frames of every `observation.*` key, "cached" only the current frame (the past
features come from the policy's cache); both load k past + chunk future actions. A shuffled
DataLoader, items/s over a fixed number of batches after the workers have started, per video
decoder (torchcodec needs the system FFmpeg libraries; it is skipped where it cannot load).

    python benchmarks/data_loading.py --root DATA --workers 0 1 --backends torchcodec pyav --modes cached exact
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
    root: Path,
    repo_id: str,
    num_workers: int,
    batch_size: int,
    n_batches: int,
    overrides: dict,
    backend: str = "pyav",
) -> dict:
    from lerobot.datasets.factory import resolve_delta_timestamps
    from lerobot.datasets.lerobot_dataset import LeRobotDataset, LeRobotDatasetMetadata

    from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig

    cfg = GHCBCConfig(device="cpu", push_to_hub=False, **overrides)
    meta = LeRobotDatasetMetadata(repo_id, root=root)
    delta = resolve_delta_timestamps(cfg, meta)
    dataset = LeRobotDataset(repo_id, root=root, delta_timestamps=delta, video_backend=backend)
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
        "video_backend": backend if storage == "video" else None,
        "history_vision_mode": cfg.history_vision_mode,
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
    p.add_argument("--backends", nargs="+", default=["pyav"], choices=["torchcodec", "pyav"])
    p.add_argument("--modes", nargs="+", default=["exact"], choices=["cached", "exact"])
    p.add_argument("--batch-size", type=int, default=8)
    p.add_argument("--batches", type=int, default=10)
    a = p.parse_args(argv)
    torch.set_num_threads(1)
    from lerobot_ghcbc.datasets.video import torchcodec_works

    backends = [b for b in a.backends if b != "torchcodec" or torchcodec_works()]
    for backend in backends:
        for mode in a.modes:
            for w in a.workers:
                try:
                    row = measure(a.root, a.repo_id, w, a.batch_size, a.batches, {"history_vision_mode": mode}, backend)
                except RuntimeError as error:  # a decoder failure is a result too, not a lost run
                    row = {"storage": "video", "video_backend": backend, "history_vision_mode": mode,
                           "num_workers": w, "items_per_s": None, "error": str(error).splitlines()[-1][:300]}  # fmt: skip
                print("RESULT " + json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
