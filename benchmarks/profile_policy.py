"""torch.profiler summary of one policy's `select_action` (or training step), top ops by CPU time.

    python -m benchmarks.profile_policy --policy ghcbc --preset cpu_resnet18 --root DATA [--train]

Uses the same construction as `policy_cost.py` (LeRobot's make_policy and preprocessor on a real
recorded dataset), so the profile explains the figures in results/benchmarks.json.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch
from torch.profiler import ProfilerActivity, profile, record_function

from benchmarks.policy_cost import build_policy


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--policy", choices=["ghcbc", "act"], required=True)
    p.add_argument("--preset", required=True)
    p.add_argument("--set", nargs="*", default=[], metavar="FIELD=JSON")
    p.add_argument("--root", type=Path, required=True)
    p.add_argument("--repo-id", default="local/bench")
    p.add_argument("--steps", type=int, default=30)
    p.add_argument("--train", action="store_true", help="profile training steps instead of select_action")
    p.add_argument("--top", type=int, default=15)
    a = p.parse_args(argv)
    from lerobot.utils.constants import ACTION

    from lerobot_ghcbc.presets import PRESETS

    torch.set_num_threads(2)
    overrides = dict(PRESETS[a.preset])
    for item in a.set:
        key, _, value = item.partition("=")
        overrides[key] = json.loads(value)
    cfg, dataset, policy, pre, _ = build_policy(a.policy, overrides, a.root, a.repo_id)
    if a.train:
        loader = iter(torch.utils.data.DataLoader(dataset, batch_size=8, shuffle=True))
        batches = [pre(next(loader)) for _ in range(a.steps)]
        policy.train()

        def step(i: int) -> None:
            loss, _ = policy.forward(batches[i])
            loss.backward()
            policy.zero_grad()

    else:
        keys = list(cfg.input_features)
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        from lerobot_ghcbc.datasets.video import best_video_backend

        single = LeRobotDataset(a.repo_id, root=a.root, video_backend=best_video_backend())
        obs = []
        for i in range(a.steps):
            item = single[i]
            batch = pre({k: item[k].unsqueeze(0) for k in keys} | {ACTION: item[ACTION].unsqueeze(0)})
            obs.append({k: v for k, v in batch.items() if k in keys})
        policy.eval()
        policy.reset()

        def step(i: int) -> None:
            with torch.inference_mode():
                policy.select_action(obs[i])

    for i in range(3):  # warm-up outside the profile
        step(i)
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        for i in range(3, a.steps):
            with record_function("step"):
                step(i)
    print(prof.key_averages().table(sort_by="cpu_time_total", row_limit=a.top))


if __name__ == "__main__":
    main()
