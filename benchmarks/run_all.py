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
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BENCH = Path(__file__).resolve().parent
PY = sys.executable
ENV = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "HF_HUB_OFFLINE": "1"}

# (label, policy, preset, extra overrides, baseline label for the ratio)
TRAIN_VARIANTS = [
    ("act (act_cpu)", "act", "act_cpu", {}, None),
    ("ghcbc cpu_resnet18, cached history", "ghcbc", "cpu_resnet18", {}, "act (act_cpu)"),
    ("ghcbc cpu_resnet18, exact history", "ghcbc", "cpu_resnet18", {"history_vision_mode": "exact"}, "act (act_cpu)"),
    ("ghcbc cpu preset (small_cnn), cached", "ghcbc", "cpu", {}, "act (act_cpu)"),
    ("act (act_paper, d512)", "act", "act_paper", {}, None),
    ("ghcbc paper sizes + resnet18, cached", "ghcbc", "paper", {"vision_backbone": "resnet18", "history_vision_mode": "cached"}, "act (act_paper, d512)"),
    ("ghcbc paper sizes + resnet18, exact", "ghcbc", "paper", {"vision_backbone": "resnet18"}, "act (act_paper, d512)"),
]  # fmt: skip
LATENCY_VARIANTS = [
    ("act (act_cpu)", "act", "act_cpu", {}, None),
    ("ghcbc cpu_resnet18", "ghcbc", "cpu_resnet18", {}, "act (act_cpu)"),
    ("act (act_paper, d512)", "act", "act_paper", {}, None),
    ("ghcbc paper sizes + resnet18", "ghcbc", "paper", {"vision_backbone": "resnet18"}, "act (act_paper, d512)"),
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


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--data-dir", type=Path, default=REPO / "outputs" / "bench")
    p.add_argument("--episodes", type=int, default=10, help="demos in the benchmark datasets (sort task)")
    p.add_argument("--train-steps", type=int, default=6, help="timed training steps per variant")
    p.add_argument("--out", type=Path, default=REPO / "results" / "benchmarks.json")
    a = p.parse_args(argv)
    t_start = time.time()
    video, png = a.data_dir / "sort_video", a.data_dir / "sort_png"
    ensure_dataset(video, "video", a.episodes)
    ensure_dataset(png, "png", a.episodes)

    train_rows = []
    for label, pol, preset, extra, base in TRAIN_VARIANTS:
        sets = [f"{k}={json.dumps(v)}" for k, v in extra.items()]
        (r,) = _results([PY, str(BENCH / "policy_cost.py"), "train", "--policy", pol, "--preset", preset,
                         "--root", str(video), "--steps", str(a.train_steps), "--set", *sets])  # fmt: skip
        train_rows.append({"label": label, "baseline": base, **r, "unit": "samples/s"})
    _with_ratio(train_rows, "samples_per_s", True)

    latency_rows = []
    for label, pol, preset, extra, base in LATENCY_VARIANTS:
        sets = [f"{k}={json.dumps(v)}" for k, v in extra.items()]
        (r,) = _results([PY, str(BENCH / "policy_cost.py"), "latency", "--policy", pol, "--preset", preset,
                         "--root", str(video), "--steps", "200", "--set", *sets])  # fmt: skip
        latency_rows.append({"label": label, "baseline": base, **r, "unit": "ms"})
    _with_ratio(latency_rows, "median_ms", False)

    loading_rows = []
    for root in (video, png):
        for r in _results(
            [PY, str(BENCH / "data_loading.py"), "--root", str(root), "--workers", "0", "1", "2"]
        ):
            loading_rows.append(
                {"label": f"{r['storage']}, num_workers={r['num_workers']}", **r, "unit": "items/s"}
            )

    sim = {}
    with tempfile.TemporaryDirectory() as tmp:
        env_json, rec_json = Path(tmp) / "env.json", Path(tmp) / "rec.json"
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
        "train_throughput": train_rows,
        "select_action_latency": latency_rows,
        "data_loading": loading_rows,
        "simulation": sim,
        "wall_s": round(time.time() - t_start, 1),
    }
    a.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = a.out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(report, indent=2) + "\n")
    tmp.replace(a.out)
    print(table("training (batch 8, 120x160)", train_rows,
                ["samples_per_s", "samples_per_s_first_pass", "ratio_to_act", "peak_rss_mib", "n_params"]))  # fmt: skip
    print(table("select_action (200-step rollout, temporal ensembling)", latency_rows,
                ["median_ms", "p99_ms", "median_ms_first_quarter", "median_ms_last_quarter", "ratio_to_act"]))  # fmt: skip
    print(table("data loading (GHCBC history window, batch 8)", loading_rows, ["items_per_s"]))
    print(f"\nwrote {a.out} in {report['wall_s']} s")


if __name__ == "__main__":
    main()
