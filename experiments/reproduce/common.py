"""What every stage of the reproduction shares: seeds, policies and rows, the run tree's layout, and
how a command runs (with the env a headless, offline machine needs)."""

from __future__ import annotations

import dataclasses
import json
import os
import shlex
import subprocess
import sys
from pathlib import Path

from experiments.reproduce.results import HEADLINE

REPO = Path(__file__).resolve().parents[2]
TASKS = ("sort", "push_button", "basketball")
DEMO_SEED = 0
# Seeds never overlap: demos 0..(a few hundred), validation (checkpoint selection) 100000..,
# test (the reported numbers) 200000..
VAL_SEED = 100_000
TEST_SEED = 200_000
EVAL_SEED = VAL_SEED  # the name older scripts import
DEFAULT_TRAIN_SEED = 1000  # lerobot-train --seed of every run made before several seeds existed

# Preset names (lerobot_ghcbc.presets) per --preset; module-level so a recipe sweep can switch them.
GHCBC_PRESET = "cpu"
ACT_PRESET = "act_cpu"
GHCBC_PAPER_PRESET = "paper"
ACT_PAPER_PRESET = "act_paper"

# Paper Table 2, as GHCBC ablations (`--policy.*` flags); `ghcbc` is row 7, the full method. Row 1
# is ACT: LeRobot's own (`act`) and `row1`, which holds the backbone and normalisation equal to
# GHCBC's (LeRobot's ACT cannot train a from-scratch-trainable normalisation).
ROWS: dict[str, dict[str, str]] = {
    "row1": {"pose_input": "joint", "latent": "cvae", "ee_pose_key": "null"},
    "row2": {"pose_input": "joint", "latent": "cvae"},
    "row3": {"pose_input": "joint+ee", "latent": "cvae"},
    "row4": {"pose_input": "gcbc", "latent": "cvae"},
    "row5": {"pose_input": "gcbc", "latent": "none"},
    "row6": {"pose_input": "gcbc", "latent": "hcbc_actions"},
    "ghcbc": {"pose_input": "gcbc", "latent": "hcbc_actions_images"},
}
POLICIES = ("ghcbc", "act", *[r for r in ROWS if r != "ghcbc"])
JOINT_POLICIES = ("act", "row1")  # trained on the joint dataset, evaluated with joint actions
LATENT_PRIOR_POLICIES = ("ghcbc",)  # also tested with z = 0 (is the HC history used? issue 13)
STAGES = ("record", "train", "evaluate", "test", "blind-floor", "collect")


@dataclasses.dataclass
class Args:
    stage: str
    tasks: list[str]
    policies: list[str]
    num_episodes: int
    steps: int
    batch_size: int
    save_freq: int
    val_episodes: int
    test_episodes: int
    eval_batch_size: int
    eval_steps: list[int] | None
    test_unfinished: bool
    num_workers: int
    device: str
    video_backend: str
    preset: str
    pretrained_weights: str
    carry_height: float | None
    episode_length: int | None
    cameras: str | None
    train_seeds: list[int]
    confirm_episodes: int
    prior_test: bool
    eval_jobs: int
    policy_flag: list[str]
    train_flag: list[str]
    init_from: Path | None
    data_dir: Path
    runs_dir: Path
    results_dir: Path
    forget: list[str]
    dry_run: bool


def run(cmd: list[str], dry_run: bool, log: Path | None = None, threads: int | None = None) -> None:
    """Run `cmd` (its output appended to `log`); `threads`: its torch/OpenMP thread count."""
    print("+", shlex.join(cmd), flush=True)
    if dry_run:
        return
    env = {
        **os.environ,
        **({"OMP_NUM_THREADS": str(threads), "MKL_NUM_THREADS": str(threads)} if threads else {}),
        "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
        "HF_HUB_OFFLINE": "1",
        "WANDB_MODE": "disabled",
        # One bar per long job: tqdm hides bars that end within 30 s (lerobot-eval's per-rollout ones).
        "TQDM_DELAY": os.environ.get("TQDM_DELAY", "30"),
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


def rel(path: Path) -> str:
    return str(path.relative_to(REPO, walk_up=True))


def space_of(pol: str) -> str:
    return "joint" if pol in JOINT_POLICIES else "ee_pose"


def dataset_root(a: Args, task: str, space: str) -> Path:
    return a.data_dir / f"{task}_{space}"


def presets_for(preset: str) -> tuple[str, str]:
    """(GHCBC preset, ACT preset) of --preset."""
    return (GHCBC_PRESET, ACT_PRESET) if preset == "cpu" else (GHCBC_PAPER_PRESET, ACT_PAPER_PRESET)


def pairs(a: Args) -> list[tuple[str, str]]:
    """(task, policy) pairs: ghcbc, act and row1 on every task, ablation rows 2-6 on sorting only."""
    return [
        (task, pol)
        for task in a.tasks
        for pol in a.policies
        if pol in HEADLINE or pol not in ROWS or task == "sort"
    ]


def run_name(pol: str, seed: int = DEFAULT_TRAIN_SEED) -> str:
    """A run's directory name: the policy, with its training seed unless it is the default one
    (so runs made before several seeds existed keep their place)."""
    return pol if seed == DEFAULT_TRAIN_SEED else f"{pol}_seed{seed}"


def run_dir_of(a: Args, task: str, pol: str, seed: int = DEFAULT_TRAIN_SEED) -> Path:
    return a.runs_dir / task / run_name(pol, seed)


def runs(a: Args) -> list[tuple[str, str, int]]:
    """(task, policy, training seed) of every run the arguments name."""
    return [(task, pol, seed) for task, pol in pairs(a) for seed in a.train_seeds]


def train_log(run_dir: Path) -> Path:
    return run_dir.parent / f"{run_dir.name}.train.log"


def launch_record(run_dir: Path) -> Path:
    """Beside the run (lerobot-train refuses an existing output dir): the commands that trained it."""
    return run_dir.parent / f"{run_dir.name}.train.json"


def last_step(run_dir: Path) -> int | None:
    state = run_dir / "checkpoints" / "last" / "training_state" / "training_step.json"
    return json.loads(state.read_text())["step"] if state.exists() else None


def target_steps(run_dir: Path) -> int | None:
    """The --steps the run was last launched with (its saved train config)."""
    cfg = run_dir / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    return json.loads(cfg.read_text()).get("steps") if cfg.exists() else None


def checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    ckpts = []
    for d in sorted((run_dir / "checkpoints").glob("[0-9]*")):
        if d.name.isdigit() and (d / "pretrained_model" / "model.safetensors").exists():
            ckpts.append((int(d.name), d / "pretrained_model"))
    return ckpts


def _recorded(a: Args, task: str, key: str) -> set:
    """``key`` of the task's recordings (their ghcbc_recording.json), one value per distinct one."""
    values = set()
    for space in ("ee_pose", "joint"):
        info = dataset_root(a, task, space) / "meta" / "ghcbc_recording.json"
        if info.exists():
            value = json.loads(info.read_text()).get(key)
            values.add(",".join(value) if isinstance(value, list) else value)
    if len(values) > 1:
        raise SystemExit(f"{task}: the EE and joint demos were recorded with different {key} {values}")
    return values


def recorded_episode_length(a: Args, task: str) -> int | None:
    """The env step limit the task's demos were recorded under, so every evaluation runs the world
    the demos came from; None: the task's default."""
    lengths = _recorded(a, task, "episode_length")
    return lengths.pop() if lengths else a.episode_length


def recorded_cameras(a: Args, task: str) -> str | None:
    """The cameras (comma-separated) the task's demos were recorded with, so the env renders what
    the policy was trained on; None: the env's default (wrist)."""
    cameras = _recorded(a, task, "cameras") - {None}
    return cameras.pop() if cameras else a.cameras
