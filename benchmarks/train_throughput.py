"""`lerobot-train` wall-clock throughput at LeRobot's defaults and the CPU levers, in one run.

    MUJOCO_GL=egl python -m benchmarks.train_throughput [--steps 100] [--warmup 50]

Measured alone (nothing else on the CPU), one variant after the other, so the ratios compare like
with like on this instance; writes results/train_throughput.json. Every variant is GHCBC's `cpu`
preset at batch 8 on a 10-episode sort dataset recorded on first use under --data-dir (video,
torchcodec where it loads; delete the folder to record it again):

- ``--num_workers`` 0 / 1 / 2 / 4 (4 is LeRobot's default; LeRobot 0.6.1 starts workers with spawn);
- two trainings side by side, one thread each, against one training with both threads (total
  samples/s: what a sweep of several runs gets from a 2-core machine);
- the wrist + external dataset (two cameras): the training cost of the second camera;
- the trunk alone (ResNet-18, GroupNorm, forward + backward + AdamW), contiguous against
  channels-last memory, at 1 and 2 threads.

Throughput is wall time between LeRobot's own log lines after the warm-up steps (their timestamps),
so data loading, logging and the optimiser are all in it.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.run_all import PY, REPO, _step_count

ENV = {
    **os.environ,
    "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
    "HF_HUB_OFFLINE": "1",
    "WANDB_MODE": "disabled",
}
LOG_LINE = re.compile(r"INFO (\d{4}-\d\d-\d\d \d\d:\d\d:\d\d) \S+ step:(\S+) ")
BATCH = 8


def record(root: Path, cameras: str, episodes: int) -> None:
    if (root / "meta" / "info.json").exists():
        return
    subprocess.run(
        [str(Path(PY).with_name("lerobot-ghcbc-record")), "--task", "sort", "--num-episodes", str(episodes),
         "--root", str(root), "--cameras", cameras, "--seed", "0", "--repo-id", "local/bench", "--no-progress"],
        check=True, env=ENV,
    )  # fmt: skip


def train_command(root: Path, out: Path, workers: int, steps: int, log_freq: int) -> list[str]:
    from lerobot_ghcbc.datasets.video import best_video_backend
    from lerobot_ghcbc.presets import as_cli_flags

    return [str(Path(PY).with_name("lerobot-train")), "--policy.type=ghcbc", *as_cli_flags("cpu"),
            "--dataset.repo_id=local/bench", f"--dataset.root={root}",
            f"--dataset.video_backend={best_video_backend()}", "--policy.device=cpu",
            "--policy.push_to_hub=false", "--wandb.enable=false", f"--steps={steps}",
            f"--save_freq={10 * steps}", f"--batch_size={BATCH}", f"--num_workers={workers}",
            f"--log_freq={log_freq}", "--seed=0", f"--output_dir={out}"]  # fmt: skip


def steps_per_s(log: str, warmup: int) -> float:
    """Steps per wall second between the first log line at or after ``warmup`` and the last one."""
    points = [(_step_count(step), dt.datetime.fromisoformat(stamp)) for stamp, step in LOG_LINE.findall(log)]
    points = [(s, t) for s, t in points if s >= warmup]
    if len(points) < 2:
        raise RuntimeError(f"too few log lines after step {warmup}:\n{log[-2000:]}")
    (s0, t0), (s1, t1) = points[0], points[-1]
    return (s1 - s0) / (t1 - t0).total_seconds()


def run_trainings(jobs: list[tuple[Path, int, dict]], warmup: int, steps: int, log_freq: int) -> list[float]:
    """Start every (dataset, workers, extra env) job at once; steps/s of each. Each writes its log to
    a file (a pipe read after another run's would stall it once full)."""
    with tempfile.TemporaryDirectory() as tmp:
        procs, logs = [], []
        for i, (root, workers, extra_env) in enumerate(jobs):
            cmd = train_command(root, Path(tmp) / f"run{i}", workers, warmup + steps, log_freq)
            print("+", " ".join(cmd), flush=True)
            logs.append(Path(tmp) / f"run{i}.log")
            with logs[-1].open("w") as out:
                procs.append(subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, text=True,
                                              env={**ENV, **extra_env}, cwd=REPO))  # fmt: skip
        codes = [p.wait() for p in procs]
        texts = [log.read_text() for log in logs]
    for code, text in zip(codes, texts, strict=True):
        if code != 0:
            raise RuntimeError(f"lerobot-train failed:\n{text[-3000:]}")
    return [round(steps_per_s(text, warmup), 3) for text in texts]


def trunk_ms(threads: int, channels_last: bool, iters: int = 15) -> float:
    """ms per forward + backward + AdamW step of the cpu preset's trunk on a batch of 8 frames."""
    out = subprocess.run(
        [PY, "-c", TRUNK_SNIPPET, str(threads), str(int(channels_last)), str(iters)],
        capture_output=True,
        text=True,
        check=True,
        env=ENV,
    )
    return round(float(out.stdout.split()[-1]), 1)


TRUNK_SNIPPET = """
import sys, time, torch
from lerobot_ghcbc.policy.backbones import build_backbone
threads, channels_last, iters = int(sys.argv[1]), bool(int(sys.argv[2])), int(sys.argv[3])
torch.set_num_threads(threads)
fmt = torch.channels_last if channels_last else torch.contiguous_format
model = build_backbone("resnet18", None, "group_norm").to(memory_format=fmt)
x = torch.randn(8, 3, 120, 160).contiguous(memory_format=fmt)
opt = torch.optim.AdamW(model.parameters(), 1e-4)
def step():
    model(x).mean().backward(); opt.step(); opt.zero_grad()
for _ in range(3):
    step()
t = time.perf_counter()
for _ in range(iters):
    step()
print(1000 * (time.perf_counter() - t) / iters)
"""


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data-dir", type=Path, default=REPO / "outputs" / "bench")
    p.add_argument("--episodes", type=int, default=10)
    p.add_argument("--steps", type=int, default=100, help="timed steps per variant, after --warmup")
    p.add_argument("--warmup", type=int, default=50)
    p.add_argument("--log-freq", type=int, default=25)
    p.add_argument("--out", type=Path, default=REPO / "results" / "train_throughput.json")
    a = p.parse_args(argv)
    if a.log_freq < 1 or a.steps < a.log_freq:
        p.error(f"--log-freq={a.log_freq} must be between 1 and --steps={a.steps}")
    if a.steps % a.log_freq or a.warmup % a.log_freq:
        p.error(f"--steps={a.steps} and --warmup={a.warmup} must be multiples of --log-freq={a.log_freq}")
    start = time.time()
    wrist, both = a.data_dir / "sort_video", a.data_dir / "sort_wrist_external"
    record(wrist, "wrist", a.episodes)
    record(both, "wrist,external", a.episodes)

    rows: list[dict] = []
    for workers in (0, 1, 2, 4):
        (sps,) = run_trainings([(wrist, workers, {})], a.warmup, a.steps, a.log_freq)
        rows.append({"label": f"num_workers={workers}", "num_workers": workers, "runs": 1, "steps_per_s": sps,
                     "samples_per_s": round(BATCH * sps, 2)})  # fmt: skip
    one_thread = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    pair = run_trainings([(wrist, 1, one_thread), (wrist, 1, one_thread)], a.warmup, a.steps, a.log_freq)
    rows.append({"label": "two runs side by side, 1 thread each, num_workers=1", "num_workers": 1, "runs": 2,
                 "steps_per_s": round(sum(pair), 3), "per_run_steps_per_s": pair,
                 "samples_per_s": round(BATCH * sum(pair), 2)})  # fmt: skip
    (sps,) = run_trainings([(both, 1, {})], a.warmup, a.steps, a.log_freq)
    rows.append({"label": "wrist + external cameras, num_workers=1", "num_workers": 1, "runs": 1,
                 "steps_per_s": sps, "samples_per_s": round(BATCH * sps, 2)})  # fmt: skip
    base = next(r for r in rows if r["label"] == "num_workers=1")["samples_per_s"]
    for r in rows:
        r["ratio_to_num_workers_1"] = round(r["samples_per_s"] / base, 3)

    trunk = [
        {
            "threads": t,
            "memory_format": "channels_last" if cl else "contiguous",
            "ms_per_step": trunk_ms(t, cl),
        }
        for t in (1, 2)
        for cl in (False, True)
    ]
    from importlib.metadata import version

    from lerobot_ghcbc.datasets.video import best_video_backend

    report = {
        "what": f"lerobot-train wall-clock throughput, GHCBC cpu preset, batch {BATCH}, "
        f"{a.episodes}-episode sort dataset (video)",
        "command": " ".join(
            ["python -m benchmarks.train_throughput", *(argv if argv is not None else sys.argv[1:])]
        ),
        "video_backend": best_video_backend(),
        "versions": {pkg: version(pkg) for pkg in ("lerobot", "torch", "torchcodec")},
        "timing": "wall time between LeRobot's log lines (1 s timestamps), one run per variant",
        "date": dt.datetime.now().isoformat(timespec="minutes"),
        "hardware": f"{os.cpu_count()} CPU cores ({platform.processor() or platform.machine()}), no GPU; alone",
        "warmup_steps": a.warmup,
        "timed_steps": a.steps,
        "lerobot_train": rows,
        "trunk_only": trunk,
        "minutes": round((time.time() - start) / 60, 1),
    }
    partial = a.out.with_suffix(".partial")
    partial.write_text(json.dumps(report, indent=1) + "\n")
    partial.replace(a.out)  # whole or not at all
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
