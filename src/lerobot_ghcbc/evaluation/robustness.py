"""``lerobot-ghcbc-robustness``: one checkpoint, every robustness condition, the same seeds.

Runs ``lerobot-eval`` once per condition (``CONDITIONS``: lighting, unseen distractor colours, wrist
camera jitter, table texture, and the default scene), each on seeds ``--seed .. --seed + n - 1``, with
the action space and image size the checkpoint needs (read as ``envs.checkpoint_fit.read_checkpoint`` does).
Writes success rates and failure categories into ``--output`` (default ``results/robustness.json``,
entries of other checkpoints and tasks kept) and the table of all entries beside it (``.md``).

    lerobot-ghcbc-robustness --policy-path outputs/ghcbc_push_button/checkpoints/last/pretrained_model \\
        --label ghcbc --task push_button --n-episodes 50 --seed 100000
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from lerobot_ghcbc.constants import ENV_TYPE
from lerobot_ghcbc.envs.checkpoint_fit import read_checkpoint
from lerobot_ghcbc.envs.perturbations import COLOURED_TASKS
from lerobot_ghcbc.errors import HelpFormatter, fail
from lerobot_ghcbc.evaluation.failures import attach_outcomes
from lerobot_ghcbc.files import locked, write_atomic
from lerobot_ghcbc.world import TASKS, check_choice

# Condition name -> --env.* overrides (the default scene first: every other row is read against it).
CONDITIONS: dict[str, dict[str, Any]] = {
    "default": {},
    "shadows": {"lighting": "shadows"},  # the paper's three shadow-casting lights
    "brighter": {"lighting": "brighter"},
    "dimmer": {"lighting": "dimmer"},
    "light_from_side": {"lighting": "side"},
    "unseen_colours": {"distractor_colours": "unseen"},
    "camera_jitter_5mm_2deg": {"camera_jitter_mm": 5, "camera_jitter_deg": 2},
    "camera_jitter_15mm_5deg": {"camera_jitter_mm": 15, "camera_jitter_deg": 5},
    "table_plain": {"table_texture": "plain"},
    "table_contrast": {"table_texture": "contrast"},
}


# What makes two runs of a label one measurement (their rows may be merged); anything else replaces it.
WHAT = ("checkpoint", "seed", "n_episodes", "lerobot_eval_args")


def applies(condition: str, task: str) -> bool:
    """Whether ``condition`` changes anything in ``task`` (basketball has no random colours)."""
    return CONDITIONS[condition].get("distractor_colours") != "unseen" or task in COLOURED_TASKS


def eval_command(
    policy_path: Path,
    task: str,
    condition: str,
    output_dir: Path,
    n_episodes: int,
    seed: int,
    batch_size: int,
    device: str | None,
    extra: list[str],
) -> list[str]:
    """The lerobot-eval command line of one condition."""
    needs = read_checkpoint(policy_path)
    env = {"task": task, **CONDITIONS[condition]}
    if needs.action_space:
        env["action_space"] = needs.action_space
    if needs.image_size:
        env["image_height"], env["image_width"] = needs.image_size
    return [
        sys.executable, "-m", "lerobot.scripts.lerobot_eval",
        f"--policy.path={policy_path}", f"--env.type={ENV_TYPE}",
        *(f"--env.{key}={value}" for key, value in env.items()),
        f"--eval.n_episodes={n_episodes}", f"--eval.batch_size={batch_size}", f"--seed={seed}",
        f"--output_dir={output_dir}",
        *([f"--policy.device={device}"] if device else []),
        *extra,
    ]  # fmt: skip


def run_suite(
    policy_path: Path,
    label: str,
    task: str,
    n_episodes: int,
    seed: int,
    output: Path,
    eval_root: Path,
    conditions: list[str] | None = None,
    batch_size: int = 1,
    device: str | None = None,
    extra: list[str] | None = None,
) -> dict[str, Any]:
    """Evaluate every condition, saving ``output`` (and its table) after each; returns this entry.

    A rerun with the same checkpoint, seeds and lerobot-eval arguments keeps the conditions already
    measured (an interrupted suite goes on where it stopped); any other rerun of the label replaces
    its entry, so one row never mixes two checkpoints or two seed ranges."""
    results = json.loads(output.read_text()) if output.exists() else {}
    what = {
        "checkpoint": str(policy_path),
        "seed": seed,
        "n_episodes": n_episodes,
        "lerobot_eval_args": list(extra or []),  # e.g. inference settings: part of what was measured
    }
    entry = results.setdefault(label, {}).setdefault(task, {})
    if any(entry.get(key) != what[key] for key in WHAT):
        entry.clear()
    entry.update({**what, "date": time.strftime("%Y-%m-%d")})
    rows = entry.setdefault("conditions", {})
    for condition in conditions or list(CONDITIONS):
        if not applies(condition, task):
            rows[condition] = {"skipped": f"nothing in {task} to change"}
            continue
        if "pc_success" in rows.get(condition, {}):
            print(f"[robustness] {label} {task} {condition}: kept ({rows[condition]['pc_success']:.0f} %)")
            continue
        out = eval_root / label / task / condition
        cmd = eval_command(
            policy_path, task, condition, out, n_episodes, seed, batch_size, device, extra or []
        )
        print(f"[robustness] {label} {task} {condition}: {' '.join(cmd[2:])}", flush=True)
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(
                f"lerobot-eval failed for condition {condition!r} (exit {proc.returncode}):\n"
                f"{proc.stderr[-3000:]}"
            )
        info = attach_outcomes(out)
        rows[condition] = {
            "env": CONDITIONS[condition],
            "pc_success": info["overall"]["pc_success"],
            "n_episodes": info["overall"]["n_episodes"],
            "failures": info["ghcbc_outcomes"]["failures"],
            "timeout_over_goal": info["ghcbc_outcomes"]["timeout_over_goal"],
            # Per episode (seed, outcome, steps), so the row can be checked and paired across
            # conditions without lerobot-eval's output directory.
            "episodes": info["ghcbc_outcomes"]["episodes"],
            "date": time.strftime("%Y-%m-%d"),
            "eval_dir": str(out),
        }
        save(output, label, task, entry)
    return entry


def save(output: Path, label: str, task: str, entry: dict[str, Any]) -> None:
    """This label's entry into ``output`` as it is on disk now, and the table of all entries beside it.
    Another suite side by side may have written since this one started: its other labels are kept,
    and so are its rows of this label when both measure the same checkpoint, seeds and arguments
    (e.g. two calls splitting the conditions)."""
    with locked(output):
        results = json.loads(output.read_text()) if output.exists() else {}
        on_disk = results.setdefault(label, {}).get(task) or {}
        if all(on_disk.get(key) == entry.get(key) for key in WHAT):  # the same measurement, other rows
            for condition, row in on_disk.get("conditions", {}).items():
                entry["conditions"].setdefault(condition, row)  # in place: the caller goes on with it
        results[label][task] = entry
        write_atomic(output, json.dumps(results, indent=2) + "\n")
        write_atomic(output.with_suffix(".md"), table(results))


def table(results: dict[str, Any]) -> str:
    """Markdown: one row per checkpoint label and task, success % per condition (n/a where not applicable)."""
    names = list(CONDITIONS)
    lines = [
        "Success % per robustness condition (`lerobot-ghcbc-robustness`; same seeds in every column).",
        "",
        "| checkpoint | task | seeds | episodes | " + " | ".join(names) + " |",
        "|---|---|---|---|" + "---|" * len(names),
    ]
    for label, tasks in results.items():
        for task, entry in tasks.items():
            cells = []
            for name in names:
                row = entry.get("conditions", {}).get(name)
                if not applies(name, task) or (row is not None and "skipped" in row):
                    cells.append("n/a")  # also where a call with --conditions never reached it
                else:
                    cells.append("" if row is None else f"{row['pc_success']:.0f}")  # "": not measured
            seeds = f"{entry['seed']}.."  # validation (100000..) or test (200000..) seeds
            lines.append(
                f"| {label} | {task} | {seeds} | {entry['n_episodes']} | " + " | ".join(cells) + " |"
            )
    return "\n".join(lines) + "\n"


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="lerobot-ghcbc-robustness",
        description="Evaluate a checkpoint with lerobot-eval under every robustness condition, same seeds.",
        formatter_class=HelpFormatter,
        epilog="Arguments after `--` go to every lerobot-eval call (e.g. -- --env.episode_length=40).",
    )
    p.add_argument("--policy-path", type=Path, required=True, help="a pretrained_model directory")
    p.add_argument("--task", required=True, help=f"one of: {', '.join(TASKS)}")
    p.add_argument("--label", default=None, help="row name in the results (default: the policy type)")
    p.add_argument("--n-episodes", type=int, default=50)
    p.add_argument("--seed", type=int, default=100000, help="first seed of every condition")
    p.add_argument("--batch-size", type=int, default=1, help="lerobot-eval --eval.batch_size")
    p.add_argument("--device", default=None, help="lerobot-eval --policy.device (default: the checkpoint's)")
    p.add_argument("--conditions", nargs="+", default=None, help=f"subset of: {', '.join(CONDITIONS)}")
    p.add_argument("--output", type=Path, default=Path("results/robustness.json"))
    p.add_argument("--eval-root", type=Path, default=Path("outputs/robustness"), help="lerobot-eval outputs")
    return p


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    extra = argv[argv.index("--") + 1 :] if "--" in argv else []
    args = build_parser().parse_args(argv[: argv.index("--")] if "--" in argv else argv)
    prog = "lerobot-ghcbc-robustness"
    try:
        check_choice("--task", args.task, TASKS)
        for condition in args.conditions or []:
            check_choice("--conditions", condition, list(CONDITIONS))
        if not (args.policy_path / "config.json").exists():
            raise ValueError(f"--policy-path {args.policy_path} has no config.json (a pretrained_model dir?)")
    except ValueError as e:
        return fail(prog, e)
    label = args.label or read_checkpoint(args.policy_path).policy_type or "policy"
    try:
        entry = run_suite(
            args.policy_path, label, args.task, args.n_episodes, args.seed, args.output, args.eval_root,
            args.conditions, args.batch_size, args.device, extra,
        )  # fmt: skip
    except RuntimeError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 1
    for name, row in entry["conditions"].items():
        print(f"{name:>26}: " + ("n/a" if "skipped" in row else f"{row['pc_success']:.0f} %"))
    print(f"-> {args.output} and {args.output.with_suffix('.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
