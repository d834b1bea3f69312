"""The command line of `python -m experiments.reproduce`: parse, check, run the stages in order."""

from __future__ import annotations

import argparse
from pathlib import Path

from experiments.reproduce import __doc__ as DOC
from experiments.reproduce.collect import stage_collect
from experiments.reproduce.common import (
    ACT_PAPER_PRESET,
    ACT_PRESET,
    DEFAULT_TRAIN_SEED,
    GHCBC_PAPER_PRESET,
    GHCBC_PRESET,
    POLICIES,
    REPO,
    STAGES,
    TASKS,
    TEST_SEED,
    VAL_SEED,
    Args,
)
from experiments.reproduce.evaluate import stage_blind_floor, stage_evaluate, stage_test
from experiments.reproduce.record import stage_record
from experiments.reproduce.results import HEADLINE
from experiments.reproduce.train import stage_train


def parse_args(argv: list[str] | None = None) -> Args:
    p = argparse.ArgumentParser(
        prog="python -m experiments.reproduce",
        description=DOC,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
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
        "--eval-jobs",
        type=int,
        default=1,
        help="evaluate, test: run this many lerobot-eval processes at once, each on cores / N threads "
        "(what it buys on this machine: benchmarks/eval_jobs.py, results/eval_jobs.json)",
    )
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
    p.add_argument(
        "--prior-test",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="test: also test GHCBC with z = 0 on the same seeds (the history diagnostic; "
        "--no-prior-test halves the test stage of a comparison that does not need it)",
    )
    p.add_argument(
        "--confirm-episodes",
        type=int,
        default=50,
        help="evaluate: re-run the top 3 checkpoints by validation on this many validation episodes "
        "once training is finished, and test the best of them (0: choose on the first validation alone)",
    )
    p.add_argument(
        "--train-seeds",
        type=int,
        nargs="+",
        default=[DEFAULT_TRAIN_SEED],
        help=f"lerobot-train --seed of each run; a seed other than {DEFAULT_TRAIN_SEED} gets its own "
        "run directory <policy>_seed<S>",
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
        help="record: the sort expert's carry height, m (default 0.20; see experiments/diagnostics/target_visibility.py)",
    )
    p.add_argument(
        "--episode-length",
        type=int,
        default=None,
        help="record: env step limit of the demos (default: the task's); evaluations follow the recording",
    )
    p.add_argument(
        "--cameras",
        default=None,
        help="record: comma-separated cameras of the demos (lerobot-ghcbc-record --cameras, default wrist); "
        "evaluations render the cameras the demos were recorded with; other than wrist it needs its own "
        "--data-dir, --runs-dir and --results-dir",
    )
    p.add_argument(
        "--policy-flag",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="train: add --policy.KEY=VALUE to each listed policy's training (ACT takes only its own "
        "fields); an experiment, so it needs its own --runs-dir and --results-dir",
    )
    p.add_argument(
        "--train-flag",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="train: add --KEY=VALUE to every lerobot-train command (e.g. "
        "dataset.image_transforms.enable=true); an experiment, so it needs its own --runs-dir and --results-dir",
    )
    absolute = lambda s: Path(s).resolve()  # noqa: E731  (rel() and summary.json need absolute paths)
    p.add_argument(
        "--init-from",
        type=absolute,
        default=None,
        metavar="CHECKPOINT",
        help="train: start each run from this checkpoint's config and weights (a pretrained_model "
        "folder) with a fresh optimiser and schedule, through lerobot-train --policy.path; with "
        "--policy-flag freeze_backbone=true, the second stage of a two-stage recipe. An experiment, "
        "so it needs its own --runs-dir and --results-dir",
    )
    p.add_argument("--data-dir", type=absolute, default=REPO / "data")
    p.add_argument("--runs-dir", type=absolute, default=REPO / "outputs" / "reproduce")
    p.add_argument("--results-dir", type=absolute, default=REPO / "results")
    p.add_argument(
        "--forget",
        nargs="+",
        default=[],
        metavar="TASK/POLICY[/SEED]",
        help="collect: drop these entries of summary.json whose runs are gone (e.g. sort/act), or one "
        "training seed's record of an entry (e.g. sort/ghcbc/1001)",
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
        "eval_jobs",
        "episode_length",
    ):
        value = getattr(ns, name)
        if value is not None and value <= 0:
            p.error(f"{flags.get(name, '--' + name.replace('_', '-'))} must be > 0, got {value}")
    if ns.confirm_episodes < 0:
        p.error(f"--confirm-episodes must be >= 0 (0: no confirmation), got {ns.confirm_episodes}")
    if min(ns.train_seeds) < 0 or len(set(ns.train_seeds)) != len(ns.train_seeds):
        p.error(
            f"--train-seeds {ns.train_seeds}: expected distinct seeds >= 0, e.g. --train-seeds 1000 1001 1002"
        )
    for item in ns.forget:
        parts = item.split("/")
        task, pol, seed = parts[0], parts[1] if len(parts) > 1 else "", parts[2:]
        if task not in TASKS or pol not in POLICIES or len(seed) > 1 or (seed and not seed[0].isdigit()):
            p.error(
                f"--forget {item}: expected TASK/POLICY or TASK/POLICY/SEED, TASK in {list(TASKS)}, "
                f"POLICY in {list(POLICIES)}, SEED a training seed (e.g. sort/ghcbc/1001)"
            )
    for option, kvs, example in (
        ("--policy-flag", ns.policy_flag, "backbone_norm=frozen_batch_norm"),
        ("--train-flag", ns.train_flag, "dataset.image_transforms.enable=true"),
    ):
        for kv in kvs:
            if "=" not in kv or kv.startswith(("=", "-")):
                p.error(f"{option} {kv!r}: expected KEY=VALUE, e.g. {option} {example}")
    if ns.cameras is not None:
        from lerobot_ghcbc.world import CAMERAS, parse_cameras

        try:
            asked = parse_cameras("--cameras", ns.cameras)
        except ValueError as error:
            p.error(str(error))
        ns.cameras = ",".join(c for c in CAMERAS if c in asked)  # one spelling per set of cameras
        if ns.cameras != "wrist" and ns.data_dir == REPO / "data":
            p.error(
                f"--cameras {ns.cameras} needs its own --data-dir (data/ holds the wrist-only demos), "
                "e.g. --data-dir data/cameras"
            )
    if ns.init_from is not None:
        if not (ns.init_from / "config.json").is_file() or not (ns.init_from / "model.safetensors").is_file():
            p.error(
                f"--init-from {ns.init_from}: not a checkpoint (no config.json and model.safetensors); "
                "give a pretrained_model folder, e.g. outputs/<run>/checkpoints/006000/pretrained_model"
            )
        from lerobot_ghcbc.policy.upgrade_checkpoint import PREPROCESSOR, is_current

        if (ns.init_from / PREPROCESSOR).is_file() and not is_current(ns.init_from):
            p.error(
                f"--init-from {ns.init_from} was saved before lerobot-ghcbc 0.2.0, and LeRobot cannot fine-tune "
                f"it; convert a copy with `python -m lerobot_ghcbc.policy.upgrade_checkpoint {ns.init_from} "
                "--output NEW` and pass --init-from NEW"
            )
        if len(ns.policies) != 1:
            p.error(
                f"--init-from starts every run from one checkpoint: give the one policy it is, e.g. "
                f"--policies ghcbc, not --policies {' '.join(ns.policies)}"
            )
    experiment = [
        *([f"--init-from {ns.init_from}"] if ns.init_from is not None else []),
        *(f"--policy-flag {kv!r}" for kv in ns.policy_flag),
        *(f"--train-flag {kv!r}" for kv in ns.train_flag),
    ]
    if ns.cameras not in (None, "wrist"):
        experiment.append(f"--cameras {ns.cameras}")
    for flag, value, default in (
        ("--runs-dir", ns.runs_dir, REPO / "outputs" / "reproduce"),
        ("--results-dir", ns.results_dir, REPO / "results"),
    ):
        if experiment and value == default:
            # Default runs would resume with their saved config, and the headline results would mix.
            p.error(f"{experiment[0]} needs its own {flag} (not the default {default})")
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
