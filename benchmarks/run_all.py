"""One command for the whole cost picture: GHCBC side by side with LeRobot's ACT on this machine.

    python benchmarks/run_all.py            # ~10 minutes on 2 cores; writes results/benchmarks.json

Every figure is measured in this run; ratios compare against ACT measured in the same run with the
same backbone (ResNet-18), image size (120 x 160), chunk (20) and batch (8). Each measurement runs
in its own process so peak memory is per variant.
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

REPO = Path(__file__).resolve().parents[1]
BENCH = Path(__file__).resolve().parent
PY = sys.executable
ENV = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "HF_HUB_OFFLINE": "1"}

# Offline: no ImageNet download for the paper-size variants (GHCBC's paper default loads them).
FROM_SCRATCH = {"pretrained_backbone_weights": None}
# (label, policy, preset, extra overrides, baseline label for the ratio)
TRAIN_VARIANTS = [
    ("act (act_cpu)", "act", "act_cpu", {}, None),
    ("ghcbc cpu (resnet18, GroupNorm), cached history", "ghcbc", "cpu", {}, "act (act_cpu)"),
    ("ghcbc cpu (resnet18, GroupNorm), exact history", "ghcbc", "cpu", {"history_vision_mode": "exact"}, "act (act_cpu)"),
    ("ghcbc cpu_small_cnn, cached", "ghcbc", "cpu_small_cnn", {}, "act (act_cpu)"),
    ("act (act_paper, d512)", "act", "act_paper", FROM_SCRATCH, None),
    ("ghcbc paper sizes + resnet18, cached", "ghcbc", "paper", {"vision_backbone": "resnet18", "history_vision_mode": "cached", **FROM_SCRATCH}, "act (act_paper, d512)"),
    ("ghcbc paper sizes + resnet18, exact", "ghcbc", "paper", {"vision_backbone": "resnet18", **FROM_SCRATCH}, "act (act_paper, d512)"),
]  # fmt: skip
# lerobot-train itself, loader included (what a user's run gets), at the README's num_workers.
E2E_VARIANTS = [
    ("act (act_cpu)", "act", "act_cpu", {}, None),
    ("ghcbc cpu (resnet18, GroupNorm), cached history", "ghcbc", "cpu", {}, "act (act_cpu)"),
    ("ghcbc cpu (resnet18, GroupNorm), exact history", "ghcbc", "cpu", {"history_vision_mode": "exact"}, "act (act_cpu)"),
    ("ghcbc cpu_small_cnn, cached", "ghcbc", "cpu_small_cnn", {}, "act (act_cpu)"),
]  # fmt: skip
E2E_WORKERS = 1  # the README's --num_workers
LATENCY_VARIANTS = [
    ("act (act_cpu)", "act", "act_cpu", {}, None),
    ("ghcbc cpu (resnet18, GroupNorm)", "ghcbc", "cpu", {}, "act (act_cpu)"),
    # What the ratio is made of: the trunk's normalisation (ACT keeps frozen batch-norm) and
    # GHCBC's own parts (row 2: the same plugin and trunk, joint input, CVAE, no history).
    ("ghcbc cpu with frozen batch-norm", "ghcbc", "cpu", {"backbone_norm": "frozen_batch_norm"}, "act (act_cpu)"),
    ("row 2 cpu (plugin, GroupNorm, joint in, CVAE)", "ghcbc", "cpu", {"pose_input": "joint", "latent": "cvae"}, "act (act_cpu)"),
    ("act (act_paper, d512)", "act", "act_paper", FROM_SCRATCH, None),
    ("ghcbc paper sizes + resnet18", "ghcbc", "paper", {"vision_backbone": "resnet18", **FROM_SCRATCH}, "act (act_paper, d512)"),
]  # fmt: skip


def _results(cmd: list[str]) -> list[dict]:
    print("+", " ".join(cmd), flush=True)
    proc = subprocess.run(cmd, capture_output=True, text=True, env=ENV, cwd=REPO)
    if proc.returncode != 0:
        raise RuntimeError(f"benchmark step failed: {' '.join(cmd)}\n{proc.stderr[-4000:]}")
    return [
        json.loads(line[len("RESULT ") :]) for line in proc.stdout.splitlines() if line.startswith("RESULT ")
    ]


def ensure_dataset(root: Path, images: str, episodes: int) -> None:
    if (root / "meta" / "info.json").exists():
        return
    rec = str(Path(PY).with_name("lerobot-ghcbc-record"))
    subprocess.run(
        [rec, "--task", "sort", "--num-episodes", str(episodes), "--root", str(root), "--images", images,
         "--seed", "0", "--repo-id", "local/bench"],
        check=True, env=ENV,
    )  # fmt: skip


LOG_WINDOW = re.compile(r"step:(\S+) .*?updt_s:([\d.]+) data_s:([\d.]+)")


def _step_count(text: str) -> int:
    """LeRobot's compact step counter ("150", "1K", "1.2K") back to an int."""
    return round(float(text[:-1]) * 1000) if text.endswith("K") else int(text)


def end_to_end(policy: str, preset: str, extra: dict, root: Path, warmup: int, steps: int) -> dict:
    """lerobot-train steps/s from LeRobot's own per-window update + data times (loader included)."""
    from lerobot_ghcbc.datasets.video import best_video_backend
    from lerobot_ghcbc.presets import PRESETS

    flags = {**PRESETS[preset], **extra}
    with tempfile.TemporaryDirectory() as out:
        cmd = [str(Path(PY).with_name("lerobot-train")), f"--policy.type={policy}",
               *[f"--policy.{k}={'null' if v is None else v}" for k, v in flags.items()],
               "--dataset.repo_id=local/bench", f"--dataset.root={root}",
               f"--dataset.video_backend={best_video_backend()}", "--policy.device=cpu",
               "--policy.push_to_hub=false", "--wandb.enable=false", f"--steps={warmup + steps}",
               f"--save_freq={10 * (warmup + steps)}", "--batch_size=8", f"--num_workers={E2E_WORKERS}",
               "--log_freq=25", "--seed=0", f"--output_dir={out}/run"]  # fmt: skip
        print("+", " ".join(cmd), flush=True)
        proc = subprocess.run(cmd, capture_output=True, text=True, env=ENV, cwd=REPO)
    if proc.returncode != 0:
        raise RuntimeError(f"lerobot-train failed: {proc.stdout[-3000:]}{proc.stderr[-3000:]}")
    windows = [(_step_count(st), float(u) + float(d)) for st, u, d in LOG_WINDOW.findall(proc.stdout + proc.stderr)]
    timed = [sec for st, sec in windows if st > warmup]
    frames = json.loads((root / "meta" / "info.json").read_text())["total_frames"]
    first_epoch = [sec for st, sec in windows if st <= max(frames // 8, 25)]
    return {
        "steps_per_s": round(1 / (sum(timed) / len(timed)), 3),
        "steps_per_s_first_epoch": round(1 / (sum(first_epoch) / len(first_epoch)), 3),
        "timed_steps": steps,
        "warmup_steps": warmup,
        "num_workers": E2E_WORKERS,
        "video_backend": best_video_backend(),
        "dataset_frames": frames,
    }


def _with_ratio(rows: list[dict], key: str, higher_is_better: bool) -> None:
    by_label = {r["label"]: r for r in rows}
    for r in rows:
        base = by_label.get(r.pop("baseline") or "")
        if base is not None:
            r["ratio_to_act"] = round(r[key] / base[key], 3)
            r["ratio_metric"] = key if higher_is_better else f"{key} (lower is better)"


def table(title: str, rows: list[dict], cols: list[str]) -> str:
    out = [f"\n{title}", "| " + " | ".join(["variant", *cols]) + " |", "|" + "---|" * (len(cols) + 1)]
    for r in rows:
        cells = [f"{r[c]:.3g}" if isinstance(r.get(c), float) else str(r.get(c, "")) for c in cols]
        out.append("| " + " | ".join([r["label"], *cells]) + " |")
    return "\n".join(out)


def write_json(path: Path, report: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(report, indent=2) + "\n")
    tmp.replace(path)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data-dir", type=Path, default=REPO / "outputs" / "bench")
    p.add_argument("--episodes", type=int, default=10, help="demos in the benchmark datasets (sort task)")
    p.add_argument("--train-steps", type=int, default=6, help="timed training steps per variant")
    p.add_argument("--e2e-steps", type=int, default=125, help="timed lerobot-train steps after warm-up")
    p.add_argument("--e2e-warmup", type=int, default=25)
    p.add_argument("--skip", nargs="*", default=[], choices=["train", "latency", "e2e_exact", "sim"],
                   help="leave out sections (e2e_exact: the exact-history lerobot-train run, ~12 min)")
    p.add_argument("--only-latency", action="store_true",
                   help="re-measure only select_action, replacing that section of --out (the rest is kept)")
    p.add_argument("--out", type=Path, default=REPO / "results" / "benchmarks.json")
    a = p.parse_args(argv)
    if a.only_latency and ("latency" in a.skip or not a.out.exists()):
        p.error(f"--only-latency replaces the select_action section of an existing --out (got {a.out}, "
                f"--skip {' '.join(a.skip)}); run without it first")  # fmt: skip
    t_start = time.time()
    video, png = a.data_dir / "sort_video", a.data_dir / "sort_png"
    ensure_dataset(video, "video", a.episodes)
    if not a.only_latency:
        ensure_dataset(png, "png", a.episodes)

    train_rows = []
    for label, pol, preset, extra, base in [] if "train" in a.skip or a.only_latency else TRAIN_VARIANTS:
        sets = [f"{k}={json.dumps(v)}" for k, v in extra.items()]
        (r,) = _results([PY, str(BENCH / "policy_cost.py"), "train", "--policy", pol, "--preset", preset,
                         "--root", str(video), "--steps", str(a.train_steps), "--set", *sets])  # fmt: skip
        train_rows.append({"label": label, "baseline": base, **r, "unit": "samples/s"})
    _with_ratio(train_rows, "samples_per_s", True)

    latency_rows = []
    for label, pol, preset, extra, base in [] if "latency" in a.skip else LATENCY_VARIANTS:
        sets = [f"{k}={json.dumps(v)}" for k, v in extra.items()]
        (r,) = _results([PY, str(BENCH / "policy_cost.py"), "latency", "--policy", pol, "--preset", preset,
                         "--root", str(video), "--steps", "200", "--set", *sets])  # fmt: skip
        latency_rows.append({"label": label, "baseline": base, **r, "unit": "ms"})
    _with_ratio(latency_rows, "median_ms", False)
    # Separate processes drift with the machine; the paired run alternates the two policies step
    # by step in one process, so its ratio is the one to trust on a shared or throttled VM.
    by_label = {label: (pol, preset, extra, base) for label, pol, preset, extra, base in LATENCY_VARIANTS}
    for row in latency_rows:
        pol, preset, extra, base = by_label[row["label"]]
        if base is None:
            continue
        b_pol, b_preset, b_extra, _ = by_label[base]
        (pair,) = _results([PY, str(BENCH / "policy_cost.py"), "latency-pair", "--policy", pol, "--preset", preset,
                            "--set", *[f"{k}={json.dumps(v)}" for k, v in extra.items()],
                            "--baseline-policy", b_pol, "--baseline-preset", b_preset,
                            "--baseline-set", *[f"{k}={json.dumps(v)}" for k, v in b_extra.items()],
                            "--root", str(video), "--steps", "200"])  # fmt: skip
        row["paired_ratio_to_act"] = round(pair["paired_ratio"], 3)
        row["paired_ratio_quartiles"] = [round(q, 3) for q in pair["paired_ratio_quartiles"]]
        row["paired_median_ms"] = pair["median_ms"]
        row["paired_baseline_median_ms"] = pair["baseline_median_ms"]
    if a.only_latency:
        report = json.loads(a.out.read_text())
        report["select_action_latency"] = latency_rows
        report["select_action_latency_measured"] = {
            "date": dt.datetime.now().isoformat(timespec="seconds"),
            "command": "python benchmarks/run_all.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        }
        write_json(a.out, report)
        print(table("select_action (200-step rollout, temporal ensembling)", latency_rows,
                    ["median_ms", "p99_ms", "ratio_to_act", "paired_ratio_to_act", "paired_ratio_quartiles"]))  # fmt: skip
        return

    e2e_rows = []
    for label, pol, preset, extra, base in E2E_VARIANTS:
        if "e2e_exact" in a.skip and extra.get("history_vision_mode") == "exact":
            continue
        r = end_to_end(pol, preset, extra, video, a.e2e_warmup, a.e2e_steps)
        print("RESULT " + json.dumps({"label": label, **r}), flush=True)
        e2e_rows.append({"label": label, "baseline": base, **r, "unit": "steps/s"})
    by_label = {r["label"]: r for r in e2e_rows}
    for r in e2e_rows:
        if (base := by_label.get(r["baseline"] or "")) is not None:
            r["ratio_to_act_first_epoch"] = round(r["steps_per_s_first_epoch"] / base["steps_per_s_first_epoch"], 3)
    _with_ratio(e2e_rows, "steps_per_s", True)

    loading_rows = []
    for root, backends in ((video, ["torchcodec", "pyav"]), (png, ["pyav"])):
        cmd = [PY, str(BENCH / "data_loading.py"), "--root", str(root), "--workers", "0", "1", "2",
               "--backends", *backends, "--modes", "cached", "exact"]  # fmt: skip
        for r in _results(cmd):
            decoder = f", {r['video_backend']}" if r["video_backend"] else ""
            label = f"{r['storage']}{decoder}, {r['history_vision_mode']} history, num_workers={r['num_workers']}"
            loading_rows.append({"label": label, **r, "unit": "items/s"})

    sim = {}
    with tempfile.TemporaryDirectory() as tmp:
        env_json, rec_json = Path(tmp) / "env.json", Path(tmp) / "rec.json"
        if "sim" not in a.skip:
            _results([PY, str(BENCH / "env_speed.py"), "--steps", "200", "--out", str(env_json)])
            sim["env_steps_per_s"] = json.loads(env_json.read_text())
            _results(
                [PY, str(BENCH / "record_speed.py"), "--num-episodes", str(a.episodes), "--output", str(rec_json)]
            )
            sim["recording"] = json.loads(rec_json.read_text())

    report = {
        "date": dt.datetime.now().isoformat(timespec="seconds"),
        "command": "python benchmarks/run_all.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "machine": {
            "cpus": os.cpu_count(),
            "platform": platform.platform(),
            "processor": platform.processor(),
            "python": platform.python_version(),
            "gpu": None,
        },
        "end_to_end_train": e2e_rows,
        "train_throughput": train_rows,
        "select_action_latency": latency_rows,
        "data_loading": loading_rows,
        "simulation": sim,
        "wall_s": round(time.time() - t_start, 1),
    }
    write_json(a.out, report)
    print(table("training (batch 8, 120x160)", train_rows,
                ["samples_per_s", "samples_per_s_first_pass", "ratio_to_act", "peak_rss_mib", "n_params"]))  # fmt: skip
    print(table("select_action (200-step rollout, temporal ensembling)", latency_rows,
                ["median_ms", "p99_ms", "ratio_to_act", "paired_ratio_to_act", "paired_ratio_quartiles"]))  # fmt: skip
    print(table("lerobot-train end to end (loader included, batch 8)", e2e_rows,
                ["steps_per_s", "steps_per_s_first_epoch", "ratio_to_act", "ratio_to_act_first_epoch"]))  # fmt: skip
    print(table("data loading (GHCBC history window, batch 8)", loading_rows, ["items_per_s"]))
    print(f"\nwrote {a.out} in {report['wall_s']} s")


if __name__ == "__main__":
    main()
