"""``lerobot-ghcbc-contact-sheet``: a PNG of every task at reset, external view + wrist view, a few seeds."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from lerobot_ghcbc.constants import WRIST_CAMERA
from lerobot_ghcbc.world import LIGHTINGS, TASKS


def render_cells(task: str, seed: int, lighting: str) -> tuple[np.ndarray, np.ndarray, str]:
    """(external view, wrist view, task description) right after ``reset(seed)``."""
    from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

    env = SawyerEnv(task=task, action_space="joint", lighting=lighting)
    obs, _ = env.reset(seed=seed)
    external, wrist, text = env.render(), obs["pixels"][WRIST_CAMERA], env.task_description
    env.close()
    return external, wrist, text


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("docs/images/tasks.png"))
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--lighting", choices=LIGHTINGS, default="default")
    args = parser.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(
        len(TASKS), 2 * len(args.seeds), figsize=(3.2 * len(args.seeds) * 2, 2.6 * len(TASKS))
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
    fig.savefig(args.out, dpi=80)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
