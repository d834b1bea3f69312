"""Convert a GHCBC checkpoint saved before lerobot-ghcbc 0.2.0 into one that LeRobot can fine-tune.

    python -m lerobot_ghcbc.policy.upgrade_checkpoint CKPT --output NEW

Such a checkpoint evaluates and deploys as it is; one of 0.1.0 also resumes (``--resume``) as it is,
one from before the annotations became ``observation.ghcbc.*`` features does not
(:mod:`lerobot_ghcbc.policy.legacy_steps`). Fine-tuning it
(``lerobot-train --policy.path=CKPT``) does not work: LeRobot then hands the normaliser the dataset's
statistics for every feature, and the old pipeline would normalise the reference poses with their own
statistics and the steps-since-toggle counter at all, unlike inference. ``NEW`` gets the same weights
and statistics in today's pipeline (:mod:`lerobot_ghcbc.policy.processor_ghcbc`); ``CKPT`` is not touched.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from lerobot.processor import NormalizerProcessorStep, PolicyProcessorPipeline

from lerobot_ghcbc.datasets.storage import atomic_output_dir
from lerobot_ghcbc.errors import HelpFormatter, UsageError, fail
from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
from lerobot_ghcbc.policy.processor_ghcbc import STACK_REFERENCES, make_ghcbc_pre_post_processors

PROG = "python -m lerobot_ghcbc.policy.upgrade_checkpoint"
PREPROCESSOR = "policy_preprocessor.json"
CHECKPOINT_FILES = ("config.json", "model.safetensors", PREPROCESSOR)
COPIED = ("config.json", "model.safetensors", "train_config.json", "README.md")


def is_current(checkpoint: Path) -> bool:
    return f'"{STACK_REFERENCES}"' in (checkpoint / PREPROCESSOR).read_text()


def _policy_type(checkpoint: Path) -> str:
    try:
        return str(json.loads((checkpoint / "config.json").read_text()).get("type"))
    except (OSError, ValueError, AttributeError) as error:
        raise UsageError(f"CKPT {checkpoint}: config.json is not a policy config ({error})") from error


def upgrade(checkpoint: Path, output: Path) -> Path:
    """Write ``output``: ``checkpoint``'s files with its processors rebuilt from its statistics."""
    missing = [name for name in CHECKPOINT_FILES if not (checkpoint / name).is_file()]
    if missing:
        raise UsageError(
            f"CKPT {checkpoint} is not a GHCBC checkpoint (no {', '.join(missing)}); pass a pretrained_model "
            "folder, e.g. outputs/<run>/checkpoints/<step>/pretrained_model"
        )
    kind = _policy_type(checkpoint)
    if kind != "ghcbc":
        raise UsageError(
            f"CKPT {checkpoint} is a {kind!r} checkpoint, not GHCBC; only GHCBC checkpoints are converted"
        )
    if output == checkpoint or checkpoint in output.parents:
        raise UsageError(
            f"--output {output} is inside CKPT {checkpoint}; choose a folder outside it (CKPT is never written to)"
        )
    if output.exists() or output.is_symlink():
        raise UsageError(f"--output {output} already exists; choose a new folder (nothing is overwritten)")
    try:
        config = GHCBCConfig.from_pretrained(checkpoint)
        pre = PolicyProcessorPipeline.from_pretrained(checkpoint, config_filename=PREPROCESSOR)
    except Exception as error:  # draccus, safetensors, json: one line instead of a traceback
        first = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise UsageError(
            f"CKPT {checkpoint} cannot be loaded ({first}); is it a complete pretrained_model folder?"
        ) from error
    stats = next((step.stats for step in pre.steps if type(step) is NormalizerProcessorStep), None)
    if not stats:
        raise UsageError(
            f"CKPT {checkpoint}: its {PREPROCESSOR} holds no normaliser statistics to convert; pass a "
            "pretrained_model folder saved by lerobot-train (it has policy_preprocessor_*.safetensors)"
        )
    new_pre, new_post = make_ghcbc_pre_post_processors(config, stats)
    with atomic_output_dir(output, overwrite=False, flag="--output") as staging:
        staging.mkdir()
        for name in COPIED:
            if (checkpoint / name).is_file():
                shutil.copy2(checkpoint / name, staging / name)
        new_pre.save_pretrained(staging)
        new_post.save_pretrained(staging)
    return output


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog=PROG, description=__doc__.split("\n\n")[0], formatter_class=HelpFormatter
    )
    p.add_argument("checkpoint", type=Path, metavar="CKPT", help="a pretrained_model folder")
    p.add_argument("--output", type=Path, required=True, help="the new checkpoint folder (must not exist)")
    args = p.parse_args(argv)
    checkpoint, output = args.checkpoint.expanduser().absolute(), args.output.expanduser().absolute()
    try:
        if (checkpoint / PREPROCESSOR).is_file() and is_current(checkpoint):
            print(f"{checkpoint} is already in the current format; fine-tune it as it is")
            return 0
        upgrade(checkpoint, output)
    except UsageError as error:
        return fail(PROG, error)
    print(f"wrote {output}; fine-tune it with lerobot-train --policy.path={output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
