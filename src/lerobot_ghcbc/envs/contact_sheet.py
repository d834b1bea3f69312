"""``lerobot-ghcbc-contact-sheet``: a PNG of every task at reset, external view + wrist view, a few seeds."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from lerobot_ghcbc.constants import WRIST_CAMERA
from lerobot_ghcbc.errors import HelpFormatter, UsageError, fail
from lerobot_ghcbc.world import LIGHTINGS, TASKS

PROG = "lerobot-ghcbc-contact-sheet"


def render_cells(task: str, seed: int, lighting: str) -> tuple[np.ndarray, np.ndarray, str]:
    """(external view, wrist view, task description) right after ``reset(seed)``."""
    from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

    env = SawyerEnv(task=task, action_space="joint", lighting=lighting)
    obs, _ = env.reset(seed=seed)
    external, wrist, text = env.render(), obs["pixels"][WRIST_CAMERA], env.task_description
    env.close()
    return external, wrist, text


def check_args(args: argparse.Namespace) -> None:
    if args.out.exists() and not args.overwrite:
        raise UsageError(
            f"--out {args.out} already exists; pass --overwrite to replace it, or choose another file"
        )
    if args.out.suffix.lower() != ".png":
        raise UsageError(f"--out {args.out}: expected a .png file, e.g. --out tasks.png")
    if bad := [seed for seed in args.seeds if seed < 0]:
        raise UsageError(f"--seeds {bad}: seeds must be >= 0, e.g. --seeds 0 1 2")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("tasks.png"), help="the PNG to write")
    parser.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--lighting", choices=LIGHTINGS, default="default")
    args = parser.parse_args(argv)
    try:
        check_args(args)
    except UsageError as error:
        return fail(PROG, error)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        len(TASKS), 2 * len(args.seeds), figsize=(3.2 * len(args.seeds) * 2, 2.6 * len(TASKS)), squeeze=False
    )
    for row, task in enumerate(TASKS):
        for k, seed in enumerate(args.seeds):
            external, wrist, text = render_cells(task, seed, args.lighting)
            for col, (img, view) in enumerate(((external, "external"), (wrist, "wrist"))):
                ax = axes[row, 2 * k + col]
                ax.imshow(img)
                ax.set_axis_off()
                ax.set_title(f"{task} seed {seed} ({view})" + (f"\n{text}" if col == 0 else ""), fontsize=8)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    partial = args.out.with_name(f".{args.out.name}.partial")
    try:
        fig.savefig(partial, dpi=80, format="png")
        partial.replace(args.out)  # atomic: never a half-written PNG at --out
    finally:
        partial.unlink(missing_ok=True)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
