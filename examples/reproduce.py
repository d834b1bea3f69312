"""Reproduce the paper's comparison: GHCBC vs LeRobot's ACT and row 1 on the three Sawyer tasks, and
the sorting ablation (Table 2 rows 2-7), through LeRobot's own `lerobot-train` / `lerobot-eval`.

Every stage skips what already exists, so the pipeline can be re-run after any interruption:

    python examples/reproduce.py record       # 50 demos per task, EE and joint action spaces
    python examples/reproduce.py train        # ghcbc (EE), act and row1 (joint): same demos/steps/batch
    python examples/reproduce.py evaluate     # every checkpoint on validation seeds 100000.. (--val-episodes)
    python examples/reproduce.py test         # best-by-validation and final checkpoint on test seeds 200000..
    python examples/reproduce.py blind-floor  # the demos' mean trajectory replayed on the test seeds
    python examples/reproduce.py collect      # results/summary.json, table.md, plots (every run on disk)
    python examples/reproduce.py all          # the six above in order

`row1` is Table 2's row 1 inside the plugin (GHCBC with joint input, CVAE latent, joint dataset: the
same backbone and normalisation as ghcbc); `act` is LeRobot's ACT. Both run on every task; the
headline gap is GHCBC vs the stronger of the two. `--policies row2 row3 ...` adds ablation rows
(sorting only). `--dry-run` prints the commands instead of running them.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import importlib.util
import json
import os
import shlex
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from results_tools import (
    HEADLINE,
    EvalPoint,
    markdown_table,
    plot_curves,
    read_eval_info,
    select_best,
    summarise,
    train_hours,
    wilson_interval,
    write_atomic,
)

from lerobot_ghcbc.presets import as_cli_flags, matching_schedule_flags

REPO = Path(__file__).resolve().parents[1]
TASKS = ("sort", "push_button", "basketball")
DEMO_SEED = 0
# Seeds never overlap: demos 0..(a few hundred), validation (checkpoint selection) 100000..,
# test (the reported numbers) 200000..
VAL_SEED = 100_000
TEST_SEED = 200_000
EVAL_SEED = VAL_SEED  # the name older scripts import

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
    policy_flag: list[str]
    data_dir: Path
    runs_dir: Path
    results_dir: Path
    forget: list[str]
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


def stage_record(a: Args) -> None:
    for task in a.tasks:
        for space in ("ee_pose", "joint"):
            root = dataset_root(a, task, space)
            if (root / "meta" / "info.json").exists():
                check_recorded_world(a, task, root)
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
            if a.episode_length is not None:
                cmd += ["--episode-length", str(a.episode_length)]
            if a.carry_height is not None and task == "sort":
                cmd += ["--carry-height", str(a.carry_height)]
            run(cmd, a.dry_run)


def check_recorded_world(a: Args, task: str, root: Path) -> None:
    """Refuse to reuse demos recorded under another --carry-height / --episode-length."""
    info_path = root / "meta" / "ghcbc_recording.json"
    info = json.loads(info_path.read_text()) if info_path.exists() else {}
    asked = {"--episode-length": a.episode_length}
    if task == "sort":
        asked["--carry-height"] = a.carry_height
    have = {
        "--episode-length": info.get("episode_length"),
        "--carry-height": info.get("expert_options", {}).get("carry_height"),
    }
    for flag, value in asked.items():
        if value is not None and value != have[flag]:
            raise SystemExit(
                f"{flag} {value}: {root} was recorded with {have[flag] or 'the default'}; "
                "pass another --data-dir (and --runs-dir, --results-dir) for this world"
            )


def recorded_episode_length(a: Args, task: str) -> int | None:
    """The env step limit the task's demos were recorded under (their ghcbc_recording.json), so
    every evaluation runs the world the demos came from; None: the task's default."""
    lengths = set()
    for space in ("ee_pose", "joint"):
        info = dataset_root(a, task, space) / "meta" / "ghcbc_recording.json"
        if info.exists():
            lengths.add(json.loads(info.read_text()).get("episode_length"))
    if len(lengths) > 1:
        raise SystemExit(
            f"{task}: the EE and joint demos were recorded with different episode lengths {lengths}"
        )
    return lengths.pop() if lengths else a.episode_length


def policy_flags(a: Args, pol: str) -> list[str]:
    ghcbc_preset, act_preset = presets_for(a.preset)
    if pol == "act":  # with GHCBC's optimiser and schedule: ACT's preset keeps the rate constant
        flags = ["--policy.type=act", *as_cli_flags(act_preset), *matching_schedule_flags(ghcbc_preset)]
    else:
        flags = ["--policy.type=ghcbc", *as_cli_flags(ghcbc_preset)]
        flags += [f"--policy.{k}={v}" for k, v in ROWS[pol].items()]
    flags += [f"--policy.{kv}" for kv in a.policy_flag]  # last, so they override the preset and row
    if a.pretrained_weights == "none":  # offline machines: no ImageNet download, for both policies
        flags = [f for f in flags if not f.startswith("--policy.pretrained_backbone_weights=")]
        flags.append("--policy.pretrained_backbone_weights=null")
    return flags


def run_dir_of(a: Args, task: str, pol: str) -> Path:
    return a.runs_dir / task / pol


def train_log(run_dir: Path) -> Path:
    return run_dir.parent / f"{run_dir.name}.train.log"


def launch_record(run_dir: Path) -> Path:
    """Beside the run (lerobot-train refuses an existing output dir): the commands that trained it."""
    return run_dir.parent / f"{run_dir.name}.train.json"


def train_command(a: Args, task: str, pol: str) -> list[str]:
    out = run_dir_of(a, task, pol)
    root = dataset_root(a, task, space_of(pol))
    return [
        bin_("lerobot-train"),
        f"--dataset.repo_id=local/{root.name}",
        f"--dataset.root={root}",
        f"--dataset.video_backend={a.video_backend}",
        *policy_flags(a, pol),
        f"--output_dir={out}",
        f"--steps={a.steps}",
        f"--batch_size={a.batch_size}",
        f"--save_freq={a.save_freq}",
        f"--num_workers={a.num_workers}",
        "--log_freq=50",
        f"--policy.device={a.device}",
        "--policy.push_to_hub=false",
        "--wandb.enable=false",
        "--seed=1000",
        f"--job_name={task}_{pol}",
    ]


def resume_command(a: Args, run_dir: Path) -> list[str]:
    """LeRobot continues the step count, optimiser and scheduler; the device, decoder and
    checkpoint schedule follow this machine and the new --steps (CLI overrides the saved config)."""
    cfg = run_dir / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    return [
        bin_("lerobot-train"),
        f"--config_path={cfg}",
        "--resume=true",
        f"--steps={a.steps}",
        f"--save_freq={a.save_freq}",
        f"--policy.device={a.device}",
        f"--dataset.video_backend={a.video_backend}",
    ]


def hardware(device: str) -> str:
    cores = f"{os.cpu_count()} CPU cores"
    if device == "cuda":
        import torch

        return f"{cores}, {torch.cuda.get_device_name(0)}"
    return f"{cores}, {'Apple GPU (mps)' if device == 'mps' else 'no GPU'}"


def record_launch(a: Args, run_dir: Path, cmd: list[str], fresh: bool) -> None:
    path = launch_record(run_dir)
    rec: dict[str, Any] = json.loads(path.read_text()) if path.exists() and not fresh else {}
    if fresh:
        ghcbc_preset, act_preset = presets_for(a.preset)
        rec = {
            "command": portable(cmd),
            "preset": a.preset,
            "policy_preset": act_preset if run_dir.name == "act" else ghcbc_preset,
            "pretrained_weights": a.pretrained_weights,
            "sessions": [],
        }
    rec.setdefault("sessions", []).append(
        {
            "started": dt.datetime.now().isoformat(timespec="seconds"),
            "command": portable(cmd),
            "device": a.device,
            "hardware": hardware(a.device),
        }
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(rec, indent=2) + "\n")


def last_step(run_dir: Path) -> int | None:
    state = run_dir / "checkpoints" / "last" / "training_state" / "training_step.json"
    return json.loads(state.read_text())["step"] if state.exists() else None


def target_steps(run_dir: Path) -> int | None:
    """The --steps the run was last launched with (its saved train config)."""
    cfg = run_dir / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    return json.loads(cfg.read_text()).get("steps") if cfg.exists() else None


def stage_train(a: Args) -> None:
    for task, pol in pairs(a):
        out = run_dir_of(a, task, pol)
        done = last_step(out)
        if done is not None and done >= a.steps:
            print(f"[train] {out} finished at step {done}, skipping")
            continue
        fresh = done is None
        cmd = train_command(a, task, pol) if fresh else resume_command(a, out)
        if fresh and out.exists() and not a.dry_run:
            shutil.rmtree(out)  # started but never checkpointed: nothing to resume from
        if not a.dry_run:
            record_launch(a, out, cmd, fresh)
        run(cmd, a.dry_run, log=train_log(out))


def checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    ckpts = []
    for d in sorted((run_dir / "checkpoints").glob("[0-9]*")):
        if d.name.isdigit() and (d / "pretrained_model" / "model.safetensors").exists():
            ckpts.append((int(d.name), d / "pretrained_model"))
    return ckpts


def eval_command(
    a: Args, task: str, pol: str, model: Path, out: Path, seed: int, n_episodes: int, extra: list[str]
) -> list[str]:
    return [
        bin_("lerobot-eval"),
        f"--policy.path={model}",
        "--env.type=ghcbc_sawyer",
        f"--env.task={task}",
        f"--env.action_space={space_of(pol)}",
        f"--eval.n_episodes={n_episodes}",
        f"--eval.batch_size={min(a.eval_batch_size, n_episodes)}",
        f"--seed={seed}",
        f"--output_dir={out}",
        f"--policy.device={a.device}",
        *([f"--env.episode_length={n}"] if (n := recorded_episode_length(a, task)) is not None else []),
        *extra,
    ]


def attach_failures(eval_dir: Path) -> None:
    """Store the episodes' failure categories in eval_info.json, so its copy in results/ has them."""
    try:
        from lerobot_ghcbc.evaluation.failures import attach_outcomes
    except ImportError:
        return
    try:
        attach_outcomes(eval_dir)
    except (FileNotFoundError, KeyError, ValueError) as e:
        print(f"[eval] no failure categories for {eval_dir.name}: {e}")


def evaluate_into(
    a: Args,
    task: str,
    pol: str,
    model: Path,
    out: Path,
    seed: int,
    n_episodes: int,
    extra: Sequence[str] = (),
) -> None:
    """One lerobot-eval run into `out`, via `out.partial`: only complete evaluations count."""
    if (out / "eval_info.json").exists():
        return
    tmp = out.with_name(out.name + ".partial")
    if tmp.exists() and not a.dry_run:
        shutil.rmtree(tmp)
    cmd = eval_command(a, task, pol, model, tmp, seed, n_episodes, list(extra))
    run(cmd, a.dry_run, log=out.parent / f"{out.name}.log")
    if not a.dry_run:
        attach_failures(tmp)
        tmp.rename(out)


def evaluations(eval_root: Path, seed: int) -> dict[int, EvalPoint]:
    """{step: evaluation} of the complete evaluations under `eval_root` (<step>/eval_info.json)."""
    return {
        int(p.parent.name): read_eval_info(p, int(p.parent.name), seed)
        for p in sorted(eval_root.glob("*/eval_info.json"))
        if p.parent.name.isdigit()  # not the .partial of an interrupted one
    }


def stage_evaluate(a: Args) -> None:
    for task, pol in pairs(a):
        run_dir = run_dir_of(a, task, pol)
        for step, model in checkpoints(run_dir):
            if a.eval_steps is not None and step not in a.eval_steps:
                continue
            evaluate_into(a, task, pol, model, run_dir / "eval" / f"{step:06d}", VAL_SEED, a.val_episodes)


def reported_steps(run_dir: Path) -> tuple[int, int] | None:
    """(best-by-validation step, final step) of a run, or None (no checkpoints or no validation)."""
    ckpts = dict(checkpoints(run_dir))
    val = evaluations(run_dir / "eval", VAL_SEED)
    validated = [p for s, p in val.items() if s in ckpts]
    if not validated:
        return None
    if missing := sorted(set(ckpts) - set(val)):
        print(f"[test] {run_dir}: checkpoints {missing} have no validation yet; best is over {sorted(val)}")
    return select_best(validated).step, max(ckpts)


def stage_test(a: Args) -> None:
    for task, pol in pairs(a):
        run_dir = run_dir_of(a, task, pol)
        done, target = last_step(run_dir), target_steps(run_dir)
        if not a.test_unfinished and (done is None or target is None or done < target):
            state = "not trained yet" if done is None else f"training not finished (step {done} of {target})"
            print(f"[test] {run_dir}: {state}, skipping (--test-unfinished tests it anyway)")
            continue
        targets = reported_steps(run_dir)
        if targets is None:
            print(f"[test] {run_dir}: no validated checkpoint yet (run evaluate first), skipping")
            continue
        ckpts = dict(checkpoints(run_dir))
        steps = sorted(set(targets))
        # The headline tests first, the z = 0 diagnostics after: a session that ends mid-stage
        # then loses a diagnostic, not a reported number.
        for step in steps:
            evaluate_into(
                a, task, pol, ckpts[step], run_dir / "test" / f"{step:06d}", TEST_SEED, a.test_episodes
            )
        if pol not in LATENT_PRIOR_POLICIES:
            continue
        for step in steps:
            out = run_dir / "test_prior" / f"{step:06d}"
            prior = ["--policy.latent_prior_at_inference=true"]
            evaluate_into(a, task, pol, ckpts[step], out, TEST_SEED, a.test_episodes, prior)


def blind_floor_available() -> bool:
    try:
        return importlib.util.find_spec("lerobot_ghcbc.evaluation.blind_floor") is not None
    except ModuleNotFoundError:
        return False


def stage_blind_floor(a: Args) -> None:
    """Per task, the demos' mean EE trajectory replayed open loop on the test seeds."""
    if not blind_floor_available():
        print("[blind-floor] lerobot_ghcbc.evaluation.blind_floor is not installed, skipping")
        return
    out = a.results_dir / "blind_floor.json"
    have = json.loads(out.read_text()) if out.exists() else {}
    for task in a.tasks:
        if (r := have.get(task)) and r.get("seed") == TEST_SEED and r.get("n_episodes") == a.test_episodes:
            print(f"[blind-floor] {task} in {out}, skipping")
            continue
        root = dataset_root(a, task, "ee_pose")
        if not (root / "meta" / "info.json").exists() and not a.dry_run:
            print(f"[blind-floor] {root} not recorded yet, skipping {task}")
            continue
        exe = bin_("lerobot-ghcbc-blind-floor")
        prog = [exe] if Path(exe).exists() else [sys.executable, "-m", "lerobot_ghcbc.evaluation.blind_floor"]
        cmd = [
            *prog,
            f"--root={root}",
            f"--task={task}",
            f"--n-episodes={a.test_episodes}",
            f"--seed={TEST_SEED}",
            f"--output={out}",
            *([f"--episode-length={n}"] if (n := recorded_episode_length(a, task)) is not None else []),
        ]
        if not a.dry_run:
            out.parent.mkdir(parents=True, exist_ok=True)
        run(cmd, a.dry_run, log=a.runs_dir / "blind_floor" / f"{task}.log")


def read_blind_floor(path: Path) -> dict[str, dict[str, Any]]:
    """{task: blind floor record for summary.json} from the blind-floor command's JSON."""
    if not path.exists():
        return {}
    out = {}
    for task, r in json.loads(path.read_text()).items():
        n = int(r["n_episodes"])
        k = sum(map(bool, r["successes"])) if "successes" in r else round(r["pc_success"] * n / 100)
        out[task] = {
            "pc_success": round(100 * k / n, 1),
            "ci95": list(wilson_interval(k, n)),
            "n_episodes": n,
            "seed": r.get("seed"),
            "seeds": f"{r['seed']}..{r['seed'] + n - 1}" if r.get("seed") is not None else None,
            "failures": r.get("failures", {}),
            "dataset": r.get("dataset"),
        }
    return out


def model_facts(run_dir: Path) -> dict[str, Any]:
    """image_shape (C, H, W as the policy sees it) and backbone from the last checkpoint's config.json."""
    ckpts = checkpoints(run_dir)
    path = ckpts[-1][1] / "config.json" if ckpts else None
    if path is None or not path.exists():
        return {"image_shape": None, "backbone": None, "backbone_weights": None}
    cfg = json.loads(path.read_text())
    shape = next(
        (f["shape"] for f in (cfg.get("input_features") or {}).values() if f.get("type") == "VISUAL"), None
    )
    if shape is not None and cfg.get("resize_shape"):
        shape = [shape[0], *cfg["resize_shape"]]
    return {
        "image_shape": shape,
        "backbone": cfg.get("vision_backbone"),
        "backbone_weights": cfg.get("pretrained_backbone_weights"),
    }


def files_of(entry: dict[str, Any]) -> list[str]:
    """The results/ files (repo-relative) a summary entry points at: eval_info copies and its video."""
    files = list(entry.get("eval_info") or [])
    for key in ("test", "test_latent_prior"):
        files += [rec["eval_info"] for rec in (entry.get(key) or {}).values() if rec and rec.get("eval_info")]
    return files + ([entry["video"]] if entry.get("video") else [])


def rank(order: tuple[str, ...], key: str) -> int:
    """Position of key in order; unknown keys sort last."""
    return order.index(key) if key in order else len(order)


def stage_collect(a: Args) -> None:
    """Summarise every evaluation; copy each eval_info.json (and the reported checkpoint's first
    episode video) into results/ so every committed number can be checked without the ignored
    outputs/ tree."""
    summary: dict[str, dict[str, Any]] = {}
    copies: list[tuple[Path, Path]] = []
    floors = read_blind_floor(a.results_dir / "blind_floor.json")
    # Always every task and policy found on disk, whatever --tasks/--policies say: summary.json
    # is rewritten whole, so collecting a subset would silently drop the other results.
    for task, pol in pairs(dataclasses.replace(a, tasks=list(TASKS), policies=list(POLICIES))):
        run_dir = run_dir_of(a, task, pol)
        val = evaluations(run_dir / "eval", VAL_SEED)
        if not val:
            continue
        tests = evaluations(run_dir / "test", TEST_SEED)
        prior = evaluations(run_dir / "test_prior", TEST_SEED) if pol in LATENT_PRIOR_POLICIES else None
        ckpts = checkpoints(run_dir)
        root = dataset_root(a, task, space_of(pol))
        info = (
            json.loads((root / "meta" / "info.json").read_text())
            if (root / "meta" / "info.json").exists()
            else {}
        )
        cfg_path = run_dir / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
        train_cfg = json.loads(cfg_path.read_text()) if cfg_path.exists() else {}
        launch = json.loads(launch_record(run_dir).read_text()) if launch_record(run_dir).exists() else {}
        run_args = dataclasses.replace(
            a,
            steps=train_cfg.get("steps", a.steps),
            batch_size=train_cfg.get("batch_size", a.batch_size),
            save_freq=train_cfg.get("save_freq", a.save_freq),
            num_workers=train_cfg.get("num_workers", a.num_workers),
            preset=launch.get("preset", a.preset),
            pretrained_weights=launch.get("pretrained_weights", a.pretrained_weights),
        )
        hours, hours_at = train_hours([train_log(run_dir)])
        points = list(val.values())
        extra_flags = f" --preset {run_args.preset}" if run_args.preset != "cpu" else ""
        if run_args.pretrained_weights != "default":
            extra_flags += f" --pretrained-weights {run_args.pretrained_weights}"
        sessions = launch.get("sessions") or [{}]
        newest = max(p.eval_info.stat().st_mtime for p in [*points, *tests.values(), *(prior or {}).values()])
        meta = {
            "train_steps": last_step(run_dir),
            "batch_size": train_cfg.get("batch_size", a.batch_size),
            "n_demos": info.get("total_episodes"),
            "eval_seeds": f"{VAL_SEED}..{VAL_SEED + points[-1].n_episodes - 1}",
            # The exact lerobot-train command that started the run (else rebuilt from its saved config).
            "command": launch.get("command") or portable(train_command(run_args, task, pol)),
            "preset": launch.get("policy_preset"),
            "reproduce": f"python examples/reproduce.py train --tasks {task} --policies {pol} "
            f"--steps {run_args.steps} --batch-size {run_args.batch_size} --save-freq {run_args.save_freq}"
            f"{extra_flags}",
            "checkpoints": rel(run_dir / "checkpoints"),
            # When the newest evaluation ran (not when collect ran: results gather over sessions).
            "date": dt.date.fromtimestamp(newest).isoformat(),
            "hardware": sessions[-1].get("hardware", f"{os.cpu_count()} CPU cores, no GPU"),
            "train_hours": hours,
            **model_facts(run_dir),
            "blind_floor": floors.get(task),
        }
        entry = summarise(
            points, meta, tests, prior, final_step=ckpts[-1][0] if ckpts else None, hours_at_step=hours_at
        )
        if entry["final_step"] != entry["train_steps"]:
            print(
                f"[collect] {task}/{pol}: trained to step {entry['train_steps']} but the last evaluated "
                f"checkpoint is step {entry['final_step']}; 'final' refers to step {entry['final_step']}"
            )
        print(
            f"[collect] {task}/{pol}: plateau={entry['plateau']} "
            f"(validation {[c['pc_success'] for c in entry['curve'][-3:]]} at steps "
            f"{[c['step'] for c in entry['curve'][-3:]]})"
        )
        dest = a.results_dir
        kept = [(pt.eval_info, dest / "eval" / task / pol / f"{pt.step:06d}.json") for pt in points]
        entry["eval_info"] = [rel(dst) for _, dst in kept]
        for key, sub, evals in (("test", "test", tests), ("test_latent_prior", "test_prior", prior or {})):
            for pt in evals.values():
                dst = dest / sub / task / pol / f"{pt.step:06d}.json"
                kept.append((pt.eval_info, dst))
                for rec in (entry.get(key) or {}).values():
                    if rec and rec["step"] == pt.step:
                        rec["eval_info"] = rel(dst)
        shown = tests.get(entry["selection"]["best_step"]) or points[-1]
        videos = sorted((shown.eval_info.parent / "videos").glob("*/eval_episode_0.mp4"))
        if videos:
            kind = "_test" if shown in tests.values() else ""
            kept.append((videos[0], dest / "videos" / f"{task}_{pol}{kind}_step{shown.step}.mp4"))
            entry["video"] = rel(kept[-1][1])
        copies += kept
        summary.setdefault(task, {})[pol] = entry
    # A run whose directory is gone (outputs/ lost with the machine, or the run made elsewhere)
    # keeps the entry an earlier collect wrote, marked carried_over: nothing measured is lost
    # when a run moves or stops. `collect --forget TASK/POLICY` drops one for good.
    summary_path = a.results_dir / "summary.json"
    previous = json.loads(summary_path.read_text()) if summary_path.exists() else {}
    kept_files: set[Path] = set()
    for task, entries in previous.items():
        for pol, old in entries.items():
            gone = not run_dir_of(a, task, pol).exists()
            if pol in summary.get(task, {}) or not gone or f"{task}/{pol}" in a.forget:
                continue
            print(f"[collect] {task}/{pol}: {rel(run_dir_of(a, task, pol))} is gone; keeping its entry")
            summary.setdefault(task, {})[pol] = {**old, "carried_over": True}
            files = [(REPO / f).resolve() for f in files_of(old)]
            if missing := [str(f) for f in files if not f.exists()]:
                print(f"[collect] {task}/{pol}: the kept entry points at missing files: {missing}")
            kept_files |= set(files)
    if not summary:
        print("[collect] nothing to collect yet")
        return
    # One order, whichever runs are on this machine: tables and plots follow TASKS and POLICIES.
    summary = {
        task: dict(sorted(summary[task].items(), key=lambda kv: rank(POLICIES, kv[0])))
        for task in sorted(summary, key=lambda t: rank(TASKS, t))
    }
    if a.dry_run:  # show what would be written, leave results/ untouched
        print(markdown_table(summary))
        return
    a.results_dir.mkdir(parents=True, exist_ok=True)
    for src, dst in copies:
        dst.parent.mkdir(parents=True, exist_ok=True)
        tmp = dst.with_name(dst.name + ".tmp")
        shutil.copyfile(src, tmp)
        tmp.replace(dst)
    # Copies that back no number in summary.json (a forgotten entry, a checkpoint no longer
    # reported) are removed, so results/ stays one consistent snapshot (git keeps the history).
    wanted = {dst.resolve() for _, dst in copies} | kept_files
    for sub in ("eval", "test", "test_prior", "videos"):
        files = (p for p in (a.results_dir / sub).rglob("*") if p.is_file())
        for stale in sorted(p for p in files if p.resolve() not in wanted):
            print(f"[collect] removing {rel(stale)}: no entry of summary.json uses it")
            stale.unlink()
    write_atomic(summary_path, json.dumps(summary, indent=2) + "\n")
    write_atomic(a.results_dir / "table.md", markdown_table(summary))
    for p in plot_curves(summary, a.results_dir):
        print(f"[collect] wrote {p}")
    print(markdown_table(summary))


def parse_args(argv: list[str] | None = None) -> Args:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("stage", choices=[*STAGES, "all"])
    p.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    p.add_argument("--policies", nargs="+", default=list(HEADLINE), choices=POLICIES)
    p.add_argument("--num-episodes", type=int, default=50, help="demos per task (paper: 50)")
    p.add_argument("--steps", type=int, default=6000, help="training steps, identical for every policy")
    p.add_argument("--batch-size", type=int, default=8, help="identical for every policy (paper code: 8)")
    p.add_argument(
        "--save-freq",
        type=int,
        default=None,
        help="checkpoint (and validation) schedule; default steps // 10",
    )
    p.add_argument(
        "--val-episodes",
        "--eval-episodes",
        dest="val_episodes",
        type=int,
        default=20,
        help=f"validation episodes per checkpoint, seeds {VAL_SEED}..",
    )
    p.add_argument(
        "--test-episodes",
        type=int,
        default=100,
        help=f"test episodes per reported checkpoint, seeds {TEST_SEED}..",
    )
    p.add_argument("--eval-batch-size", type=int, default=2)
    p.add_argument(
        "--eval-steps",
        type=int,
        nargs="+",
        default=None,
        help="validate only the checkpoints saved at these steps (default: every saved checkpoint)",
    )
    p.add_argument(
        "--test-unfinished",
        action="store_true",
        help="test runs whose training has not reached its --steps yet (interim numbers)",
    )
    p.add_argument("--num-workers", type=int, default=1)
    p.add_argument(
        "--device", default=None, help="torch device for training and evaluation (default: cuda > mps > cpu)"
    )
    p.add_argument(
        "--video-backend", default=None, help="dataset decoder (default: torchcodec if it works, else pyav)"
    )
    p.add_argument(
        "--preset",
        choices=["cpu", "paper"],
        default="cpu",
        help=f"cpu: {GHCBC_PRESET} / {ACT_PRESET} presets (2-core machine); "
        f"paper: {GHCBC_PAPER_PRESET} / {ACT_PAPER_PRESET} (Table 3)",
    )
    p.add_argument(
        "--pretrained-weights",
        choices=["default", "none"],
        default="default",
        help="none: train both backbones from scratch (--policy.pretrained_backbone_weights=null; offline machines)",
    )
    p.add_argument(
        "--carry-height",
        type=float,
        default=None,
        help="record: the sort expert's carry height, m (default 0.20; see benchmarks/target_visibility.py)",
    )
    p.add_argument(
        "--episode-length",
        type=int,
        default=None,
        help="record: env step limit of the demos (default: the task's); evaluations follow the recording",
    )
    p.add_argument(
        "--policy-flag",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="train: add --policy.KEY=VALUE to each listed policy's training (ACT takes only its own "
        "fields); an experiment, so it needs its own --runs-dir and --results-dir",
    )
    absolute = lambda s: Path(s).resolve()  # noqa: E731  (rel() and summary.json need absolute paths)
    p.add_argument("--data-dir", type=absolute, default=REPO / "data")
    p.add_argument("--runs-dir", type=absolute, default=REPO / "outputs" / "reproduce")
    p.add_argument("--results-dir", type=absolute, default=REPO / "results")
    p.add_argument(
        "--forget",
        nargs="+",
        default=[],
        metavar="TASK/POLICY",
        help="collect: drop these entries of summary.json whose runs are gone (e.g. sort/act)",
    )
    p.add_argument("--dry-run", action="store_true")
    ns = p.parse_args(argv)
    flags = {"val_episodes": "--val-episodes"}
    for name in (
        "num_episodes",
        "steps",
        "batch_size",
        "save_freq",
        "val_episodes",
        "test_episodes",
        "eval_batch_size",
        "episode_length",
    ):
        value = getattr(ns, name)
        if value is not None and value <= 0:
            p.error(f"{flags.get(name, '--' + name.replace('_', '-'))} must be > 0, got {value}")
    for item in ns.forget:
        task, _, pol = item.partition("/")
        if task not in TASKS or pol not in POLICIES:
            p.error(
                f"--forget {item}: expected TASK/POLICY, TASK in {list(TASKS)}, POLICY in {list(POLICIES)}"
            )
    for kv in ns.policy_flag:
        if "=" not in kv or kv.startswith(("=", "-")):
            p.error(
                f"--policy-flag {kv!r}: expected KEY=VALUE, e.g. --policy-flag backbone_norm=frozen_batch_norm"
            )
    for flag, value, default in (
        ("--runs-dir", ns.runs_dir, REPO / "outputs" / "reproduce"),
        ("--results-dir", ns.results_dir, REPO / "results"),
    ):
        if ns.policy_flag and value == default:
            # Default runs would resume with their saved config, and the headline results would mix.
            p.error(f"--policy-flag {ns.policy_flag[0]!r} needs its own {flag} (not the default {default})")
    if ns.save_freq is None:
        ns.save_freq = max(1, ns.steps // 10)  # checkpoints at least every 10 % of the run
    elif ns.save_freq > max(1, ns.steps // 10):
        print(
            f"[reproduce] --save-freq {ns.save_freq} checkpoints less often than every 10 % of {ns.steps} steps"
        )
    if ns.device is None:
        from lerobot_ghcbc.device import best_device

        ns.device = best_device()
    if ns.video_backend is None:
        from lerobot_ghcbc.datasets.video import best_video_backend

        ns.video_backend = best_video_backend()
    return Args(**vars(ns))


def main(argv: list[str] | None = None) -> None:
    a = parse_args(argv)
    stages = {
        "record": stage_record,
        "train": stage_train,
        "evaluate": stage_evaluate,
        "test": stage_test,
        "blind-floor": stage_blind_floor,
        "collect": stage_collect,
    }
    for s in STAGES if a.stage == "all" else [a.stage]:
        stages[s](a)


if __name__ == "__main__":
    main()
