"""Find the CPU recipe by measurement: learning per CPU-minute on push_button (the cheap task).

    python -m experiments.sweeps.recipe_sweep                 # every variant not measured yet
    python -m experiments.sweeps.recipe_sweep --only A B      # chosen variants
    python -m experiments.sweeps.recipe_sweep --time          # each variant's speed alone (100 steps), then collect
    python -m experiments.sweeps.recipe_sweep --collect       # results/recipe.json + plot from what is on disk

Each variant trains with `lerobot-train` on the recorded push_button demos (`python
python -m experiments.reproduce record --tasks push_button`), saves 4 checkpoints, and each checkpoint is
scored by `lerobot-eval` on 20 validation episodes (seeds 100000..). Training speed is LeRobot's
own per-step timing (update + data seconds, averaged over the logged windows, so start-up and
checkpoint writes are excluded), measured by `--time` in a short run of each variant with nothing
else on the CPU, because a second heavy job distorts speeds here by 8-20x. Scores per variant: CPU-minutes to the first
checkpoint at >= 80 %, and success at a 20-minute training budget (the last checkpoint within it).
Resumable: a variant whose evaluations exist is not re-run.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from experiments.reproduce.collect import copy_portable
from experiments.reproduce.results import wilson_interval, write_atomic
from experiments.sweeps.recipe_table import BUDGET_MIN, TARGET, markdown
from lerobot_ghcbc.datasets.video import best_video_backend
from lerobot_ghcbc.presets import PRESETS

REPO = Path(__file__).resolve().parents[2]

RUNS = REPO / "outputs" / "recipe"
DATA = REPO / "data"
TASK = "push_button"
EVAL_SEED = 100_000
EVAL_EPISODES = 20
N_CHECKPOINTS = 4

# name -> what differs from the sweep's base, the `cpu_small_cnn` preset (small CNN with GroupNorm,
# d 256, 120 x 160, lr 1e-4, constant schedule, batch 8, 50 demos, cached history); `policy` act is
# LeRobot's ACT with the `act_cpu` preset. The winner became the `cpu` preset.
# Spelled out, so that retuning the presets (the winner became `cpu`) never rewrites what was swept.
SWEEP_BASE: dict[str, object] = {**PRESETS["cpu_small_cnn"], "scheduler": "constant"}
# Variant M on that base, which became the `cpu` recipe; C, D, E, K and N vary one thing from it.
RECIPE: dict[str, object] = {"vision_backbone": "resnet18", "scheduler": "cosine"}


def two_seeds(name: str, spec: dict) -> dict[str, dict]:
    """A variant on training seeds 1000 and 1001 (one seed's curve says little at 20 episodes); the
    second is timed as the first, since a training seed changes nothing per step."""
    return {name: spec, f"{name}_seed1001": {**spec, "seed": 1001, "timed_as": name}}


# 64 x 80 images cost 0.63 x a step at 120 x 160 (L against F): 600 steps of the recipe at that
# size cost what ~380 do at full size, inside the slow instance's ~400-step budget (issue 34 item 7).
W_SPEC: dict = {"policy": "ghcbc", "steps": 600, "overrides": {**RECIPE, "resize_shape": "[64,80]"}}

VARIANTS: dict[str, dict] = {
    "A_small_cnn": {"policy": "ghcbc", "steps": 1600},
    "B_small_cnn_64x80": {"policy": "ghcbc", "steps": 1600, "overrides": {"resize_shape": "[64,80]"}},
    "F_resnet18_groupnorm": {"policy": "ghcbc", "steps": 800, "overrides": {"vision_backbone": "resnet18"}},
    "G_resnet18_frozenbn": {
        "policy": "ghcbc",
        "steps": 800,
        "overrides": {"vision_backbone": "resnet18", "backbone_norm": "frozen_batch_norm"},
    },
    "H_act_resnet18": {"policy": "act", "steps": 800},
    "I_small_cnn_exact_history": {  # 21 frames per sample through the trunk: compare with A at step 800
        "policy": "ghcbc",
        "steps": 800,
        "overrides": {"history_vision_mode": "exact"},
    },
    "L_resnet18_groupnorm_64x80": {
        "policy": "ghcbc",
        "steps": 1600,
        "overrides": {"vision_backbone": "resnet18", "resize_shape": "[64,80]"},
    },
    "M_resnet18_groupnorm_cosine": {
        "policy": "ghcbc",
        "steps": 1000,
        "overrides": {"vision_backbone": "resnet18", "scheduler": "cosine"},
    },
    "C_recipe_lr3e-4": {
        "policy": "ghcbc",
        "steps": 1000,
        "overrides": {**RECIPE, "optimizer_lr": 3e-4, "optimizer_lr_backbone": 3e-4},
    },
    "D_recipe_10demos": {"policy": "ghcbc", "steps": 1000, "episodes": 10, "overrides": RECIPE},
    "E_recipe_batch16": {"policy": "ghcbc", "steps": 1000, "batch_size": 16, "overrides": RECIPE},
    # Free bits: KL below 0.5 nats per latent dimension costs nothing (the HC posterior collapses
    # to the prior by step 200 without it; see kld_active_dims in the training log).
    "K_recipe_free_bits": {"policy": "ghcbc", "steps": 1000, "overrides": {**RECIPE, "kl_free_nats": 0.5}},
    # LeRobot's ACT with the recipe's cosine schedule instead of its own constant rate (H).
    # (presets.matching_schedule_flags("cpu") when it ran, spelled out like the rest.)
    "N_act_resnet18_cosine": {
        "policy": "act",
        "steps": 1000,
        "train_flags": [
            "--use_policy_training_preset=false",
            "--optimizer.type=adamw",
            "--optimizer.lr=0.0001",
            "--optimizer.weight_decay=0.0001",
            "--scheduler.type=cosine_decay_with_warmup",
            "--scheduler.num_warmup_steps=2000",
            "--scheduler.num_decay_steps=100000",
            "--scheduler.peak_lr=0.0001",
            "--scheduler.decay_lr=1e-05",
        ],
    },
    # Issue 34 item 7, the quickstart on a slow instance (~0.9 steps/s: 10 min leave ~400 steps):
    # the recipe at 400 steps (cosine over the run) and the levers that may learn faster per step,
    # each on two training seeds (one seed's curve says little at 20 episodes).
    **{
        key: spec
        for name, extra in {
            "P_recipe_400": {},
            "Q_recipe_400_lr3e-4": {"optimizer_lr": 3e-4, "optimizer_lr_backbone": 3e-4},
            "R_recipe_400_free_bits": {"kl_free_nats": 0.5},
            "S_recipe_400_lr3e-4_free_bits": {
                "optimizer_lr": 3e-4,
                "optimizer_lr_backbone": 3e-4,
                "kl_free_nats": 0.5,
            },
        }.items()
        for key, spec in two_seeds(
            name, {"policy": "ghcbc", "steps": 400, "overrides": {**RECIPE, **extra}}
        ).items()
    },
    # Batch 16 learnt less per CPU-minute than 8 (E against M): does 4 learn more? The same samples
    # as 400 steps of batch 8 (P), in twice the steps, on the same two training seeds.
    **two_seeds(
        "T_recipe_800_batch4", {"policy": "ghcbc", "steps": 800, "batch_size": 4, "overrides": RECIPE}
    ),
    # Timed alone (2026-12-19, results/recipe.json `timings`): batch 4 at 0.69 x batch 8's time per
    # step, so a step's cost is partly fixed and a larger batch may learn more per CPU-minute.
    **two_seeds(
        "U_recipe_300_batch16", {"policy": "ghcbc", "steps": 300, "batch_size": 16, "overrides": RECIPE}
    ),
    # The 400-step runs swing by 30-60 points between checkpoints: does an average of the weights
    # (ema_decay 0.99, ~100 steps) hold the good ones? P's recipe, the same two training seeds.
    **two_seeds(
        "V_recipe_400_ema0.99",
        {"policy": "ghcbc", "steps": 400, "overrides": {**RECIPE, "ema_decay": 0.99}},
    ),
    # Issue 34 item 7's sixth round: the recipe at 64 x 80 (W_SPEC above).
    **two_seeds("W_recipe_600_64x80", W_SPEC),
    # Both seeds reached 80 % at step 600, the first recipe to: a third seed before adopting it.
    "W_recipe_600_64x80_seed1002": {**W_SPEC, "seed": 1002, "timed_as": "W_recipe_600_64x80"},
    # W at 500 steps: the quickstart at ~5 min here has no margin for an instance 2x slower. Seed
    # 1000 reached 60 % at step 500, so the other seeds were not run.
    "X_recipe_500_64x80": {**W_SPEC, "steps": 500, "timed_as": "W_recipe_600_64x80"},
    "J_row1_resnet18_groupnorm": {  # paper row 1 inside the plugin: like-for-like with F
        "policy": "ghcbc",
        "space": "joint",
        "steps": 800,
        "overrides": {
            "vision_backbone": "resnet18",
            "pose_input": "joint",
            "latent": "cvae",
            "ee_pose_key": None,
        },
    },
}


def bin_(name: str) -> str:
    exe = Path(sys.executable).with_name(name)
    return str(exe) if exe.exists() else name


def env() -> dict[str, str]:
    return {
        **os.environ,
        "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
        "HF_HUB_OFFLINE": "1",
        "WANDB_MODE": "disabled",
        "TQDM_DELAY": os.environ.get("TQDM_DELAY", "30"),
    }


def train_command(name: str, spec: dict, device: str) -> list[str]:
    space = spec.get("space", "ee_pose")
    root = DATA / f"{TASK}_{space}"
    steps = spec["steps"]
    base = PRESETS["act_cpu"] if spec["policy"] == "act" else SWEEP_BASE
    flags = {**base, **spec.get("overrides", {})}
    cmd = [
        bin_("lerobot-train"),
        f"--policy.type={spec['policy']}",
        *[f"--policy.{k}={'null' if v is None else v}" for k, v in flags.items()],
        f"--dataset.repo_id=local/{root.name}",
        f"--dataset.root={root}",
        f"--dataset.video_backend={best_video_backend()}",
        f"--policy.device={device}",
        "--policy.push_to_hub=false",
        "--wandb.enable=false",
        f"--steps={steps}",
        f"--save_freq={steps // N_CHECKPOINTS}",
        f"--batch_size={spec.get('batch_size', 8)}",
        "--num_workers=1",
        "--log_freq=50",
        f"--seed={spec.get('seed', 1000)}",
        f"--output_dir={RUNS / name}",
        *spec.get("train_flags", []),
    ]
    if "episodes" in spec:
        cmd.append(f"--dataset.episodes=[{','.join(str(i) for i in range(spec['episodes']))}]")
    return cmd


LOG_LINE = re.compile(r"step:(\S+) .*?updt_s:([\d.]+) data_s:([\d.]+)")


def step_seconds(log: Path) -> float | None:
    """Mean seconds per training step from LeRobot's logged windows (update + data time)."""
    windows = [float(u) + float(d) for _, u, d in LOG_LINE.findall(log.read_text())]
    return sum(windows[1:]) / len(windows[1:]) if len(windows) > 1 else None  # first: warm-up


def run_variant(name: str, spec: dict, device: str) -> None:
    out = RUNS / name
    log = RUNS / f"{name}.train.log"
    state = out / "checkpoints" / "last" / "training_state" / "training_step.json"
    done = json.loads(state.read_text())["step"] if state.exists() else None
    if done is None or done < spec["steps"]:
        cmd = train_command(name, spec, device)
        if done is not None:  # interrupted: LeRobot resumes the step count and optimiser state
            config = out / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
            cmd = [bin_("lerobot-train"), f"--config_path={config}", "--resume=true"]
        elif out.exists():
            shutil.rmtree(out)  # started but never checkpointed: nothing to resume from
        RUNS.mkdir(parents=True, exist_ok=True)
        load_before = os.getloadavg()[0]
        start = time.time()
        with log.open("a") as f:
            subprocess.run(cmd, check=True, env=env(), stdout=f, stderr=subprocess.STDOUT)
        meta = {
            "wall_s": round(time.time() - start, 1),
            "load_before": load_before,
            "load_after": os.getloadavg()[0],
        }
        (out / "sweep_meta.json").write_text(json.dumps(meta))
    space = spec.get("space", "ee_pose")
    for ckpt in sorted((out / "checkpoints").glob("[0-9]*")):
        dst = out / "eval" / ckpt.name
        if (dst / "eval_info.json").exists():
            continue
        tmp = dst.with_name(dst.name + ".partial")
        shutil.rmtree(tmp, ignore_errors=True)
        cmd = [
            bin_("lerobot-eval"),
            f"--policy.path={ckpt / 'pretrained_model'}",
            f"--policy.device={device}",
            "--env.type=ghcbc_sawyer",
            f"--env.task={TASK}",
            f"--env.action_space={space}",
            f"--eval.n_episodes={EVAL_EPISODES}",
            "--eval.batch_size=2",
            f"--seed={EVAL_SEED}",
            f"--output_dir={tmp}",
        ]
        with (out / "eval.log").open("a") as f:
            subprocess.run(cmd, check=True, env=env(), stdout=f, stderr=subprocess.STDOUT)
        tmp.rename(dst)


def time_alone(name: str, spec: dict, device: str, steps: int = 100) -> None:
    """Seconds per step of a variant from a short run of its own with nothing else on the CPU:
    the sweep's trainings share the cores with evaluations and other work, so their own logged
    speeds are not fit to report. Writes outputs/recipe/<name>.timing.json."""
    out = RUNS / f"{name}.timing"
    shutil.rmtree(out, ignore_errors=True)
    timed = {**spec, "steps": steps}
    cmd = [c for c in train_command(name, timed, device) if not c.startswith(("--output_dir", "--save_freq"))]
    cmd += [f"--output_dir={out}", f"--save_freq={10 * steps}", "--log_freq=25"]
    log = RUNS / f"{name}.timing.log"
    RUNS.mkdir(parents=True, exist_ok=True)  # a fresh machine has no outputs/ yet
    load = os.getloadavg()[0]
    with log.open("w") as f:
        subprocess.run(cmd, check=True, env=env(), stdout=f, stderr=subprocess.STDOUT)
    shutil.rmtree(out, ignore_errors=True)
    result = {"seconds_per_step": step_seconds(log), "steps": steps, "load_before": load,
              "date": dt.datetime.now().isoformat(timespec="seconds"), "hardware": hardware()}  # fmt: skip
    (RUNS / f"{name}.timing.json").write_text(json.dumps(result))
    print(
        f"[sweep] {name}: {result['seconds_per_step']:.3f} s/step alone (load before {load:.2f})", flush=True
    )


def hardware() -> str:
    """The CPU a timing ran on: instances of one kind differ 2-3x, so a speed names its machine."""
    cpuinfo = Path("/proc/cpuinfo")
    models = [line.split(":", 1)[1].strip() for line in cpuinfo.read_text().splitlines()
              if line.startswith("model name")] if cpuinfo.exists() else []  # fmt: skip
    return f"{os.cpu_count()} CPU cores" + (f", {models[0]}" if models else "") + ", no GPU"


def summarise(name: str, spec: dict, timings: dict[str, dict] | None = None) -> dict | None:
    """A variant's entry from its run on disk; its speed is the one measured alone, from this
    machine's timing file or else `timings` (results/recipe.json's), else its own shared one."""
    out = RUNS / name
    points = []
    for info in sorted((out / "eval").glob("[0-9]*/eval_info.json")):
        overall = json.loads(info.read_text())["overall"]
        n = int(overall["n_episodes"])
        k = round(overall["pc_success"] * n / 100)
        points.append({"step": int(info.parent.name), "pc_success": round(100 * k / n, 1), "n_episodes": n,
                       "ci95": list(wilson_interval(k, n))})  # fmt: skip
    if not points:
        return None
    timed = spec.get("timed_as", name)
    timing = RUNS / f"{timed}.timing.json"
    alone = json.loads(timing.read_text()) if timing.exists() else (timings or {}).get(timed)
    # CPU-minutes from the speed measured alone when there is one, else the run's own (shared) speed.
    seconds = alone["seconds_per_step"] if alone else step_seconds(RUNS / f"{name}.train.log")
    meta = json.loads((out / "sweep_meta.json").read_text()) if (out / "sweep_meta.json").exists() else {}
    for p in points:
        p["cpu_minutes"] = round(p["step"] * seconds / 60, 2) if seconds else None
    reached = [p for p in points if p["pc_success"] >= TARGET and p["cpu_minutes"] is not None]
    within = [p for p in points if p["cpu_minutes"] is not None and p["cpu_minutes"] <= BUDGET_MIN]
    newest = max(info.stat().st_mtime for info in (out / "eval").glob("[0-9]*/eval_info.json"))
    return {
        "name": name,
        "measured": dt.date.fromtimestamp(newest).isoformat(),
        "policy": spec["policy"],
        "dataset": f"data/{TASK}_{spec.get('space', 'ee_pose')}",
        "demos": spec.get("episodes", 50),
        "batch_size": spec.get("batch_size", 8),
        "overrides": spec.get("overrides", {}),
        "train_flags": spec.get("train_flags", []),
        "steps": spec["steps"],
        "seconds_per_step": round(seconds, 4) if seconds else None,
        "seconds_per_step_measured": "alone (short run, nothing else running)"
        if alone
        else "during the sweep (CPU shared)",
        "load_average": [meta.get("load_before"), meta.get("load_after")],
        "curve": points,
        "cpu_minutes_to_80": reached[0]["cpu_minutes"] if reached else None,
        "success_at_budget": within[-1]["pc_success"] if within else None,
        "budget_covered_minutes": points[-1]["cpu_minutes"],
        "command": " ".join(train_command(name, spec, "cpu")).replace(f"{REPO}/", ""),
    }


def collect() -> Path:
    """results/recipe.json from the runs on disk; a variant whose run is gone (another machine, an
    earlier session) keeps its committed entry. Each run's eval files are copied to results/recipe/."""
    path = REPO / "results" / "recipe.json"
    previous = json.loads(path.read_text()) if path.exists() else {}
    committed = {e["name"]: e for e in previous.get("variants", [])}
    # Every speed measured alone (`--time`), trained or not: side-by-side ratios need all of them.
    # `timings` holds each variant's latest; an earlier one it replaces moves to `timings_superseded`.
    timings = dict(previous.get("timings", {}))
    superseded = list(previous.get("timings_superseded", []))
    for t in sorted(RUNS.glob("*.timing.json")):
        name, new = t.name.removesuffix(".timing.json"), json.loads(t.read_text())
        old = timings.get(name)
        if old == new or (old and old.get("date", "") > new.get("date", "")):
            continue  # already kept, or older than the committed one (made on another machine)
        if old:
            superseded.append({"name": name, **old})
        timings[name] = new
    entries = []
    for name, spec in VARIANTS.items():
        if entry := summarise(name, spec, timings):
            entries.append(entry)
            for info in sorted((RUNS / name / "eval").glob("[0-9]*/eval_info.json")):
                copy_portable(info, REPO / "results" / "recipe" / name / f"{info.parent.name}.json")
        elif name in committed:
            entries.append(committed[name])
    result = {
        "task": TASK,
        "date": dt.date.today().isoformat(),
        "hardware": f"{os.cpu_count()} CPU cores, no GPU",
        "eval": f"{EVAL_EPISODES} episodes per checkpoint, validation seeds {EVAL_SEED}..",
        "budget_minutes": BUDGET_MIN,
        "target_pc": TARGET,
        "variants": entries,
        "timings": timings,
        "timings_superseded": superseded,
    }
    write_atomic(path, json.dumps(result, indent=2) + "\n")
    write_atomic(REPO / "results" / "recipe.md", markdown(entries))
    plot(entries, REPO / "results" / "recipe.png")
    return path


def plot(entries: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for e in entries:
        xs = [p["cpu_minutes"] for p in e["curve"]]
        if None in xs:
            continue
        ax.plot(xs, [p["pc_success"] for p in e["curve"]], marker="o", label=e["name"])
    ax.axhline(TARGET, color="grey", ls=":", lw=1)
    ax.axvline(BUDGET_MIN, color="grey", ls=":", lw=1)
    ax.set_xlabel("training CPU-minutes (LeRobot's per-step time x steps)")
    ax.set_ylabel(f"push_button success % ({EVAL_EPISODES} validation episodes)")
    ax.set_ylim(-3, 103)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", nargs="+", choices=sorted(VARIANTS), help="variants to run (default: all)")
    p.add_argument("--collect", action="store_true", help="only write results/recipe.json and the plot")
    p.add_argument("--time", action="store_true", help="time each variant alone (100 steps), then collect")
    p.add_argument("--device", default=None, help="cuda, mps or cpu (default: the best available)")
    a = p.parse_args(argv)
    from lerobot_ghcbc.device import best_device

    device = a.device or best_device()
    if a.time:
        # A second-seed variant is timed as its base (a training seed changes nothing per step).
        names = dict.fromkeys(VARIANTS[n].get("timed_as", n) for n in a.only or list(VARIANTS))
        for name in names:
            time_alone(name, VARIANTS[name], device)
    elif not a.collect:
        for name in a.only or list(VARIANTS):
            print(f"[sweep] {name}", flush=True)
            run_variant(name, VARIANTS[name], device)
            collect()
    print(f"[sweep] wrote {collect()}")


if __name__ == "__main__":
    main()
