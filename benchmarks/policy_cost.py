"""GHCBC's cost next to LeRobot's ACT, measured in one process per variant.

Training throughput: batches are drawn once from a real recorded LeRobotDataset through LeRobot's
own dataset factory and preprocessor, kept in memory, then timed through forward + backward +
AdamW step, so the figure is the model's cost alone (data loading is measured separately by
`data_loading.py`). Policies are built with `lerobot.policies.factory.make_policy`, as
lerobot-train builds them. Run as a module by `benchmarks/run_all.py`, or by hand:

    python benchmarks/policy_cost.py train --policy act --preset act_cpu --root DATA
    python benchmarks/policy_cost.py latency --policy ghcbc --preset cpu_resnet18 --root DATA
    python benchmarks/policy_cost.py latency-pair --policy ghcbc --preset cpu \
        --baseline-policy act --baseline-preset act_cpu --root DATA
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import time
from pathlib import Path

import torch


def build_policy(policy_type: str, overrides: dict, root: Path, repo_id: str):
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.datasets.factory import resolve_delta_timestamps
    from lerobot.datasets.lerobot_dataset import LeRobotDataset, LeRobotDatasetMetadata
    from lerobot.policies.factory import make_policy, make_pre_post_processors
    from lerobot.utils.import_utils import register_third_party_plugins

    from lerobot_ghcbc.datasets.video import best_video_backend

    register_third_party_plugins()
    cfg = PreTrainedConfig.get_choice_class(policy_type)(device="cpu", push_to_hub=False, **overrides)
    meta = LeRobotDatasetMetadata(repo_id, root=root)
    dataset = LeRobotDataset(
        repo_id,
        root=root,
        delta_timestamps=resolve_delta_timestamps(cfg, meta),
        video_backend=best_video_backend(),
    )
    policy = make_policy(cfg, ds_meta=meta)
    pre, post = make_pre_post_processors(cfg, dataset_stats=meta.stats)
    return cfg, dataset, policy, pre, post


def _peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def train_step(policy, optim, batch: dict) -> float:
    """Seconds for one forward + backward + optimiser step of `policy` on `batch`."""
    t0 = time.perf_counter()
    loss, _ = policy.forward(batch)
    loss.backward()
    optim.step()
    optim.zero_grad()
    return time.perf_counter() - t0


def measure_train(
    policy_type: str, overrides: dict, root: Path, repo_id: str, batch_size: int, steps: int
) -> dict:
    torch.manual_seed(0)
    _, dataset, policy, pre, _ = build_policy(policy_type, overrides, root, repo_id)
    loader = torch.utils.data.DataLoader(dataset, batch_size=batch_size, shuffle=True, num_workers=0)
    it = iter(loader)
    batches = [pre(next(it)) for _ in range(steps)]
    policy.train()
    optim = torch.optim.AdamW(policy.get_optim_params(), lr=1e-5)

    def one_pass() -> list[float]:
        return [train_step(policy, optim, batch) for batch in batches]

    cold = one_pass()  # first sight of every frame: a feature cache (if any) is filled here
    warm = one_pass()  # steady state: what the bulk of a long training run costs
    return {
        "samples_per_s": batch_size * len(warm) / sum(warm),
        "samples_per_s_first_pass": batch_size * len(cold) / sum(cold),
        "step_ms_median": 1000 * statistics.median(warm),
        "peak_rss_mib": _peak_rss_mib(),
        "n_params": sum(p.numel() for p in policy.parameters()),
        "batch_size": batch_size,
        "timed_steps": len(warm),
    }


def _rollout(policy_type: str, overrides: dict, root: Path, repo_id: str, n_steps: int):
    """A policy ready for select_action and `n_steps` preprocessed observations (current frame
    only, as at evaluation) from the frames of recorded episodes."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from lerobot.utils.constants import ACTION

    from lerobot_ghcbc.datasets.video import best_video_backend

    torch.manual_seed(0)
    cfg, _, policy, pre, _ = build_policy(policy_type, overrides, root, repo_id)
    single = LeRobotDataset(repo_id, root=root, video_backend=best_video_backend())
    keys = list(cfg.input_features)
    observations = []
    for i in range(n_steps):
        item = single[i % len(single)]
        batch = pre({k: item[k].unsqueeze(0) for k in keys} | {ACTION: item[ACTION].unsqueeze(0)})
        observations.append({k: v for k, v in batch.items() if k in keys})
    policy.eval()
    policy.reset()
    return policy, observations


def _timed(policy, obs) -> float:
    t0 = time.perf_counter()
    policy.select_action(obs)
    return time.perf_counter() - t0


def measure_latency(policy_type: str, overrides: dict, root: Path, repo_id: str, n_steps: int) -> dict:
    """`select_action` over an `n_steps` rollout fed with the frames of recorded episodes."""
    policy, observations = _rollout(policy_type, overrides, root, repo_id, n_steps)
    with torch.inference_mode():
        times = [_timed(policy, obs) for obs in observations]
    times_ms = sorted(1000 * t for t in times[5:])  # the first steps warm up allocator and caches
    quarter = len(times) // 4
    return {
        "median_ms": statistics.median(times_ms),
        "p99_ms": times_ms[int(0.99 * (len(times_ms) - 1))],
        "median_ms_first_quarter": 1000 * statistics.median(times[5:quarter]),
        "median_ms_last_quarter": 1000 * statistics.median(times[-quarter:]),
        "steps": n_steps,
        "peak_rss_mib": _peak_rss_mib(),
    }


def measure_latency_pair(variant: tuple[str, dict], baseline: tuple[str, dict], root: Path, repo_id: str,
                         n_steps: int) -> dict:  # fmt: skip
    """The variant's and the baseline's rollouts in one process, one step of each in turn (the
    order alternating), so the machine's speed drifting over seconds (this VM's 25-50 %) hits
    both alike: the ratio is the median of the per-step ratios."""
    runs = [_rollout(kind, overrides, root, repo_id, n_steps) for kind, overrides in (variant, baseline)]
    times: list[list[float]] = [[], []]
    with torch.inference_mode():
        for i in range(n_steps):
            for j in (0, 1) if i % 2 == 0 else (1, 0):
                policy, observations = runs[j]
                times[j].append(_timed(policy, observations[i]))
    ratios = sorted(v / b for v, b in zip(times[0][5:], times[1][5:], strict=True))
    n = len(ratios)
    return {
        "median_ms": 1000 * statistics.median(times[0][5:]),
        "baseline_median_ms": 1000 * statistics.median(times[1][5:]),
        "paired_ratio": statistics.median(ratios),
        "paired_ratio_quartiles": [ratios[n // 4], ratios[(3 * n) // 4]],
        "steps": n_steps,
    }


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=["train", "latency", "latency-pair"])
    p.add_argument("--policy", choices=["ghcbc", "act"], required=True)
    p.add_argument("--preset", required=True, help="a name from lerobot_ghcbc.presets")
    p.add_argument("--set", nargs="*", default=[], metavar="FIELD=JSON", help="extra config overrides")
    p.add_argument("--root", type=Path, required=True)
    p.add_argument("--repo-id", default="local/bench")
    p.add_argument("--batch-size", type=int, default=8)
    p.add_argument("--steps", type=int, default=8)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--baseline-policy", choices=["ghcbc", "act"], help="latency-pair: the baseline")
    p.add_argument("--baseline-preset", help="latency-pair: the baseline's preset")
    p.add_argument("--baseline-set", nargs="*", default=[], metavar="FIELD=JSON")
    a = p.parse_args(argv)
    if a.what == "latency-pair" and not (a.baseline_policy and a.baseline_preset):
        p.error("latency-pair needs --baseline-policy and --baseline-preset (e.g. act act_cpu)")
    from lerobot_ghcbc.presets import PRESETS

    torch.set_num_threads(a.threads)

    def overrides_of(preset: str, sets: list[str]) -> dict:
        overrides = dict(PRESETS[preset])
        for item in sets:
            key, _, value = item.partition("=")
            overrides[key] = json.loads(value)
        return overrides

    overrides = overrides_of(a.preset, a.set)
    if a.what == "train":
        out = measure_train(a.policy, overrides, a.root, a.repo_id, a.batch_size, a.steps)
    elif a.what == "latency-pair":
        baseline = (a.baseline_policy, overrides_of(a.baseline_preset, a.baseline_set))
        out = measure_latency_pair((a.policy, overrides), baseline, a.root, a.repo_id, a.steps)
    else:
        out = measure_latency(a.policy, overrides, a.root, a.repo_id, a.steps)
    print("RESULT " + json.dumps(out))


if __name__ == "__main__":
    main()
