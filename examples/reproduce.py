"""Reproduce the paper's comparison: GHCBC vs LeRobot's ACT on the three Sawyer tasks, and the
sorting ablation (Table 2 rows 2-7), through LeRobot's own `lerobot-train` / `lerobot-eval`.

Every stage is idempotent or resumable, so the whole pipeline can be re-run after an interruption:

    python examples/reproduce.py record      # 50 demos per task, EE and joint action spaces
    python examples/reproduce.py train       # ghcbc (EE out) and act (joint in/out), same demos/steps/batch
    python examples/reproduce.py evaluate    # every saved checkpoint, 50 episodes, fixed eval seeds
    python examples/reproduce.py collect     # results/summary.json, table.md, plots (every run on disk)
    python examples/reproduce.py all         # the four above in order

`--policies row2 row3 ...` selects ablation rows (sorting only by default). `--dry-run` prints the
commands instead of running them.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import json
import os
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from results_tools import markdown_table, plot_curves, read_eval_info, summarise, write_atomic

from lerobot_ghcbc.presets import as_cli_flags

REPO = Path(__file__).resolve().parents[1]
TASKS = ("sort", "push_button", "basketball")
EVAL_SEED = 100_000  # evaluation seeds 100000.. never overlap the demo seeds 0..(a few hundred)
DEMO_SEED = 0

# Paper Table 2. Row 1 is LeRobot's own ACT (joint in / joint out); rows 2-7 are GHCBC ablations
# with EE-pose output. `row7` is the full method and is reported as `ghcbc`.
ROWS: dict[str, dict[str, str]] = {
    "row2": {"pose_input": "joint", "latent": "cvae"},
    "row3": {"pose_input": "joint+ee", "latent": "cvae"},
    "row4": {"pose_input": "gcbc", "latent": "cvae"},
    "row5": {"pose_input": "gcbc", "latent": "none"},
    "row6": {"pose_input": "gcbc", "latent": "hcbc_actions"},
    "ghcbc": {"pose_input": "gcbc", "latent": "hcbc_actions_images"},
}
POLICIES = ("ghcbc", "act", *[r for r in ROWS if r != "ghcbc"])


@dataclasses.dataclass
class Args:
    stage: str
    tasks: list[str]
    policies: list[str]
    num_episodes: int
    steps: int
    batch_size: int
    save_freq: int
    eval_episodes: int
    eval_batch_size: int
    eval_steps: list[int] | None
    num_workers: int
    data_dir: Path
    runs_dir: Path
    results_dir: Path
    preset: str
    dry_run: bool


def run(cmd: list[str], dry_run: bool, log: Path | None = None) -> None:
    print("+", shlex.join(cmd), flush=True)
    if dry_run:
        return
    env = {
        **os.environ,
        "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
        "HF_HUB_OFFLINE": "1",
        "WANDB_MODE": "disabled",
    }
    if log is None:
        subprocess.run(cmd, check=True, env=env)
        return
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("a") as f:
        subprocess.run(cmd, check=True, env=env, stdout=f, stderr=subprocess.STDOUT)


def portable(cmd: list[str]) -> str:
    """A command as a user would type it in the repo root: bare entry points, repo-relative paths."""
    prefix = f"{REPO}/"
    return shlex.join([Path(cmd[0]).name, *(c.replace(prefix, "") for c in cmd[1:])])


def bin_(name: str) -> str:
    exe = Path(sys.executable).with_name(name)
    return str(exe) if exe.exists() else name


def dataset_root(a: Args, task: str, space: str) -> Path:
    return a.data_dir / f"{task}_{space}"


def pairs(a: Args) -> list[tuple[str, str]]:
    """(task, policy) pairs: ghcbc and act on every task, ablation rows on sorting only."""
    out = []
    for task in a.tasks:
        for pol in a.policies:
            if pol in ROWS and pol != "ghcbc" and task != "sort":
                continue
            out.append((task, pol))
    return out


def stage_record(a: Args) -> None:
    for task in a.tasks:
        for space in ("ee_pose", "joint"):
            root = dataset_root(a, task, space)
            if (root / "meta" / "info.json").exists():
                print(f"[record] {root} exists, skipping")
                continue
            cmd = [
                bin_("lerobot-ghcbc-record"),
                "--task",
                task,
                "--action-space",
                space,
                "--num-episodes",
                str(a.num_episodes),
                "--root",
                str(root),
                "--seed",
                str(DEMO_SEED),
            ]
            run(cmd, a.dry_run)


def train_command(a: Args, task: str, pol: str) -> list[str]:
    out = a.runs_dir / task / pol
    common = [
        f"--output_dir={out}",
        f"--steps={a.steps}",
        f"--batch_size={a.batch_size}",
        f"--save_freq={a.save_freq}",
        f"--num_workers={a.num_workers}",
        "--log_freq=50",
        "--policy.device=cpu",
        "--policy.push_to_hub=false",
        "--dataset.video_backend=pyav",
        "--wandb.enable=false",
        "--seed=1000",
        f"--job_name={task}_{pol}",
    ]
    if pol == "act":
        root = dataset_root(a, task, "joint")
        flags = ["--policy.type=act", *as_cli_flags("act_cpu" if a.preset == "cpu" else "act_paper")]
    else:
        root = dataset_root(a, task, "ee_pose")
        flags = ["--policy.type=ghcbc", *as_cli_flags("cpu_resnet18" if a.preset == "cpu" else "paper")]
        flags += [f"--policy.{k}={v}" for k, v in ROWS[pol].items()]
    return [
        bin_("lerobot-train"),
        f"--dataset.repo_id=local/{root.name}",
        f"--dataset.root={root}",
        *flags,
        *common,
    ]


def last_step(run_dir: Path) -> int | None:
    state = run_dir / "checkpoints" / "last" / "training_state" / "training_step.json"
    return json.loads(state.read_text())["step"] if state.exists() else None


def stage_train(a: Args) -> None:
    for task, pol in pairs(a):
        out = a.runs_dir / task / pol
        done = last_step(out)
        cmd = train_command(a, task, pol)
        if done is not None and done >= a.steps:
            print(f"[train] {out} finished at step {done}, skipping")
            continue
        if done is not None:  # resume: LeRobot continues the step count, optimiser and scheduler
            cfg = out / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
            cmd = [bin_("lerobot-train"), f"--config_path={cfg}", "--resume=true", f"--steps={a.steps}"]
        elif out.exists() and not a.dry_run:
            shutil.rmtree(out)  # started but never checkpointed: nothing to resume from
        run(cmd, a.dry_run, log=out.parent / f"{pol}.train.log")


def checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    ckpts = []
    for d in sorted((run_dir / "checkpoints").glob("[0-9]*")):
        if (d / "pretrained_model" / "model.safetensors").exists():
            ckpts.append((int(d.name), d / "pretrained_model"))
    return ckpts


def stage_evaluate(a: Args) -> None:
    for task, pol in pairs(a):
        run_dir = a.runs_dir / task / pol
        space = "joint" if pol == "act" else "ee_pose"
        for step, model in checkpoints(run_dir):
            if a.eval_steps is not None and step not in a.eval_steps:
                continue
            out = run_dir / "eval" / f"{step:06d}"
            if (out / "eval_info.json").exists():
                continue
            tmp = out.with_name(out.name + ".partial")
            if tmp.exists() and not a.dry_run:
                shutil.rmtree(tmp)
            cmd = [
                bin_("lerobot-eval"),
                f"--policy.path={model}",
                "--env.type=ghcbc_sawyer",
                f"--env.task={task}",
                f"--env.action_space={space}",
                f"--eval.n_episodes={a.eval_episodes}",
                f"--eval.batch_size={a.eval_batch_size}",
                f"--seed={EVAL_SEED}",
                f"--output_dir={tmp}",
                "--policy.device=cpu",
            ]
            run(cmd, a.dry_run, log=run_dir / "eval" / f"{step:06d}.log")
            if not a.dry_run:
                tmp.rename(out)  # only complete evaluations count


def stage_collect(a: Args) -> None:
    """Summarise every evaluation; copy each eval_info.json (and the final checkpoint's first
    episode video) into results/ so every committed number can be checked without the ignored
    outputs/ tree."""
    summary: dict = {}
    copies: list[tuple[Path, Path]] = []
    # Always every task and policy found on disk, whatever --tasks/--policies say: summary.json
    # is rewritten whole, so collecting a subset would silently drop the other results.
    for task, pol in pairs(dataclasses.replace(a, tasks=list(TASKS), policies=list(POLICIES))):
        run_dir = a.runs_dir / task / pol
        points = [
            read_eval_info(p, int(p.parent.name)) for p in sorted((run_dir / "eval").glob("*/eval_info.json"))
        ]
        if not points:
            continue
        root = dataset_root(a, task, "joint" if pol == "act" else "ee_pose")
        info = (
            json.loads((root / "meta" / "info.json").read_text())
            if (root / "meta" / "info.json").exists()
            else {}
        )
        cfg_path = run_dir / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
        train_cfg = json.loads(cfg_path.read_text()) if cfg_path.exists() else {}
        run_args = dataclasses.replace(
            a,
            steps=train_cfg.get("steps", a.steps),
            batch_size=train_cfg.get("batch_size", a.batch_size),
            save_freq=train_cfg.get("save_freq", a.save_freq),
            num_workers=train_cfg.get("num_workers", a.num_workers),
        )
        meta = {
            "train_steps": last_step(run_dir),
            "batch_size": train_cfg.get("batch_size", a.batch_size),
            "n_demos": info.get("total_episodes"),
            "eval_seeds": f"{EVAL_SEED}..{EVAL_SEED + points[-1].n_episodes - 1}",
            # The exact lerobot-train command, rebuilt from the run's own saved train config.
            "command": portable(train_command(run_args, task, pol)),
            "reproduce": f"python examples/reproduce.py train --tasks {task} --policies {pol} "
            f"--steps {run_args.steps} --batch-size {run_args.batch_size} --save-freq {run_args.save_freq}",
            "checkpoints": str((run_dir / "checkpoints").relative_to(REPO, walk_up=True)),
            # When the newest evaluation ran (not when collect ran: results gather over sessions).
            "date": dt.date.fromtimestamp(points[-1].eval_info.stat().st_mtime).isoformat(),
            "hardware": f"{os.cpu_count()} CPU cores, no GPU",
        }
        entry = summarise(points, meta)
        if entry["final_step"] != entry["train_steps"]:
            print(
                f"[collect] {task}/{pol}: trained to step {entry['train_steps']} but the last evaluated "
                f"checkpoint is step {entry['final_step']}; 'final' refers to step {entry['final_step']}"
            )
        kept = [(pt.eval_info, a.results_dir / "eval" / task / pol / f"{pt.step:06d}.json") for pt in points]
        videos = sorted((points[-1].eval_info.parent / "videos").glob("*/eval_episode_0.mp4"))
        if videos:
            kept.append((videos[0], a.results_dir / "videos" / f"{task}_{pol}_step{points[-1].step}.mp4"))
            entry["video"] = str(kept[-1][1].relative_to(REPO, walk_up=True))
        entry["eval_info"] = [str(dst.relative_to(REPO, walk_up=True)) for _, dst in kept[: len(points)]]
        copies += kept
        summary.setdefault(task, {})[pol] = entry
    if not summary:
        print("[collect] nothing to collect yet")
        return
    if a.dry_run:  # show what would be written, leave results/ untouched
        print(markdown_table(summary))
        return
    a.results_dir.mkdir(parents=True, exist_ok=True)
    for src, dst in copies:
        dst.parent.mkdir(parents=True, exist_ok=True)
        tmp = dst.with_name(dst.name + ".tmp")
        shutil.copyfile(src, tmp)
        tmp.replace(dst)
    # Copies whose run is no longer on disk (deleted or retracted) would back no number in
    # summary.json; remove them so results/ stays one consistent snapshot (git keeps the history).
    wanted = {dst for _, dst in copies}
    for sub in ("eval", "videos"):
        for stale in sorted(p for p in (a.results_dir / sub).rglob("*") if p.is_file() and p not in wanted):
            print(f"[collect] removing {stale}: its run is not in {a.runs_dir}")
            stale.unlink()
    write_atomic(a.results_dir / "summary.json", json.dumps(summary, indent=2) + "\n")
    write_atomic(a.results_dir / "table.md", markdown_table(summary))
    for p in plot_curves(summary, a.results_dir):
        print(f"[collect] wrote {p}")
    print(markdown_table(summary))


def parse_args(argv: list[str] | None = None) -> Args:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("stage", choices=["record", "train", "evaluate", "collect", "all"])
    p.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    p.add_argument("--policies", nargs="+", default=["ghcbc", "act"], choices=POLICIES)
    p.add_argument("--num-episodes", type=int, default=50, help="demos per task (paper: 50)")
    p.add_argument("--steps", type=int, default=6000, help="training steps, identical for every policy")
    p.add_argument("--batch-size", type=int, default=8, help="identical for every policy (paper code: 8)")
    p.add_argument("--save-freq", type=int, default=1000, help="checkpoint (and later evaluation) schedule")
    p.add_argument("--eval-episodes", type=int, default=50)
    p.add_argument("--eval-batch-size", type=int, default=2)
    p.add_argument(
        "--eval-steps",
        type=int,
        nargs="+",
        default=None,
        help="evaluate only the checkpoints saved at these steps (default: every saved checkpoint)",
    )
    p.add_argument("--num-workers", type=int, default=1)
    p.add_argument(
        "--preset",
        choices=["cpu", "paper"],
        default="cpu",
        help="cpu: small backbone/dims for this 2-core machine (ACT matched); paper: Table 3",
    )
    p.add_argument("--data-dir", type=Path, default=REPO / "data")
    p.add_argument("--runs-dir", type=Path, default=REPO / "outputs" / "reproduce")
    p.add_argument("--results-dir", type=Path, default=REPO / "results")
    p.add_argument("--dry-run", action="store_true")
    ns = p.parse_args(argv)
    for name in ("num_episodes", "steps", "batch_size", "save_freq", "eval_episodes", "eval_batch_size"):
        if getattr(ns, name) <= 0:
            p.error(f"--{name.replace('_', '-')} must be > 0, got {getattr(ns, name)}")
    return Args(**vars(ns))


def main(argv: list[str] | None = None) -> None:
    a = parse_args(argv)
    stages = ["record", "train", "evaluate", "collect"] if a.stage == "all" else [a.stage]
    for s in stages:
        {"record": stage_record, "train": stage_train, "evaluate": stage_evaluate, "collect": stage_collect}[
            s
        ](a)


if __name__ == "__main__":
    main()
