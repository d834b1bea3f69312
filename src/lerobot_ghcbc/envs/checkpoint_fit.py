"""Does a checkpoint fit the env it is about to be evaluated in? Stop before the first episode if not.

An EE-pose checkpoint in a joint-action env (or a joint one, e.g. LeRobot's ACT of the paper's row 1,
in an EE env) runs to the end and scores 0 % without a word: both action spaces have 8 channels.
A checkpoint trained on other image sizes may run too. So while lerobot-eval parses its command line,
``SawyerEnvConfig.__post_init__`` reads what the ``--policy.path`` checkpoint needs and compares it
with the env config: another action space or image size is an error naming both sides (raised as
``GHCBCConfigError``, which LeRobot's parser prints as ``error: ...``); another task, a warning.
It lives with the env config, which needs it, and reads only files: no policy, dataset or
evaluation code is imported.

What a checkpoint needs is read from what LeRobot writes for any policy, so LeRobot's own ACT
checkpoints trained on our datasets are covered too (first source found wins):

- image size: ``config.json`` ``input_features["observation.images.wrist"]`` (C, H, W);
- cameras: the ``observation.images.<name>`` input features of ``config.json`` (only those of a
  GHCBC ``image_key`` / ``image_keys`` where set); each must be one of ``--env.cameras``;
- action space: ``config.json`` ``action_feature_names`` (LeRobot's ``make_policy`` fills it from the
  dataset for configs that declare it), else the ``action`` names in the training dataset's
  ``meta/info.json`` (its root from ``train_config.json``), else the normaliser statistics saved with
  the checkpoint (joint targets track ``observation.state``, EE targets ``observation.ee_pose``);
- task: the dataset's ``meta/ghcbc_recording.json``, else the training env (``train_config.json``
  ``env.task``), else a task name in the dataset's repo id;
- episode length: the dataset's ``meta/ghcbc_recording.json`` (demos recorded with
  ``--episode-length``, e.g. sort's higher carry, need as many steps; another one is a warning).
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from draccus.utils import DecodingError

from lerobot_ghcbc.constants import (
    ACTION,
    ENV_TYPE,
    OBS_EE_POSE,
    OBS_IMAGES,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    RECORDING_INFO,
)
from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.world import TASKS, action_space_of

logger = logging.getLogger(__name__)

# Normaliser statistics: a checkpoint's action mean lies this much closer (ratio) to one pose's mean
# than to the other's before the action space is read from them.
STATS_MARGIN = 0.5


class EnvMismatchError(GHCBCConfigError):
    """The checkpoint was trained for another action space or image size than the env provides
    (one error per line)."""

    def __init__(self, errors: list[str]) -> None:
        DecodingError.__init__(self, (), "\n".join(errors))  # one error per line, not joined into one
        self.field = None


@dataclass
class CheckpointNeeds:
    """What a checkpoint was trained on; each field with where it was read (None: unknown)."""

    path: Path
    policy_type: str | None = None
    image_size: tuple[int, int] | None = None
    cameras: tuple[str, ...] = ()  # env camera names of the observation.images.* the policy reads
    action_space: str | None = None
    task: str | None = None
    episode_length: int | None = None  # the demos' env step limit, where they were recorded with one
    image_source: str = ""
    action_source: str = ""
    task_source: str = ""


def read_checkpoint(path: str | Path) -> CheckpointNeeds:
    """Read ``CheckpointNeeds`` from a ``pretrained_model`` directory (see the module docstring)."""
    path = Path(path)
    config = _json(path / "config.json") or {}
    train = _json(path / "train_config.json") or {}
    needs = CheckpointNeeds(path=path, policy_type=config.get("type"))

    # The env renders every camera at one size: the wrist image's, else the first camera's, is it.
    features = config.get("input_features") or {}
    image_keys = sorted(k for k in features if k.startswith(f"{OBS_IMAGES}."))
    image_keys.sort(key=lambda k: k != OBS_WRIST_IMAGE)
    image = features[image_keys[0]] if image_keys else None
    if image and len(image.get("shape", ())) == 3:
        needs.image_size = (int(image["shape"][1]), int(image["shape"][2]))
        needs.image_source = f"config.json input_features[{image_keys[0]!r}]"

    needs.cameras = _cameras(config)

    dataset = train.get("dataset") or {}
    root = Path(dataset["root"]) if dataset.get("root") else None
    info = _json(root / "meta" / "info.json") if root else None
    recording = _json(root / RECORDING_INFO) if root else None

    if space := action_space_of(config.get("action_feature_names")):
        needs.action_space, needs.action_source = space, "config.json action_feature_names"
    elif info and (space := action_space_of(info.get("features", {}).get(ACTION, {}).get("names"))):
        needs.action_space, needs.action_source = space, f"action names of the training dataset {root}"
    elif space := _action_space_from_stats(path):
        needs.action_space = space
        needs.action_source = "the checkpoint's normaliser statistics (action mean vs state / EE-pose means)"

    if recording and recording.get("episode_length"):
        needs.episode_length = int(recording["episode_length"])
    env = train.get("env") or {}
    repo_tasks = [t for t in TASKS if t in str(dataset.get("repo_id", ""))]
    if recording and recording.get("task") in TASKS:
        needs.task, needs.task_source = recording["task"], f"the training dataset's {RECORDING_INFO}"
    elif env.get("type") == ENV_TYPE and env.get("task") in TASKS:
        needs.task, needs.task_source = env["task"], "train_config.json env.task"
    elif len(repo_tasks) == 1:
        needs.task, needs.task_source = repo_tasks[0], f"the dataset repo id {dataset['repo_id']!r}"
    return needs


def mismatches(needs: CheckpointNeeds, env_cfg: Any) -> tuple[list[str], list[str]]:
    """(errors, warnings) of evaluating the checkpoint ``needs`` in the env ``env_cfg`` (a SawyerEnvConfig)."""
    errors, warnings = [], []
    ckpt = f"checkpoint {needs.path}"
    if needs.action_space and needs.action_space != env_cfg.action_space:
        errors.append(
            f"{ckpt} outputs {needs.action_space} actions (from {needs.action_source}), but the env has "
            f"--env.action_space={env_cfg.action_space}: its actions would be applied as "
            f"{env_cfg.action_space} targets. Evaluate it with --env.action_space={needs.action_space}."
        )
    env_size = (env_cfg.image_height, env_cfg.image_width)
    if needs.image_size and needs.image_size != env_size:
        h, w = needs.image_size
        errors.append(
            f"{ckpt} takes {h} x {w} images (from {needs.image_source}), but the env renders "
            f"{env_size[0]} x {env_size[1]} (--env.image_height={env_size[0]} --env.image_width={env_size[1]}). "
            f"Evaluate it with --env.image_height={h} --env.image_width={w}."
        )
    if missing := [name for name in needs.cameras if name not in env_cfg.camera_names]:
        errors.append(
            f"{ckpt} reads the cameras {list(needs.cameras)} (config.json input_features), but the env renders "
            f"--env.cameras={env_cfg.cameras}, without {missing}. Evaluate it with "
            f"--env.cameras={','.join(needs.cameras)}."
        )
    if needs.action_space is None:
        warnings.append(
            f"{ckpt}: cannot tell which action space it was trained on (no action_feature_names in "
            "config.json, training dataset not found, no normaliser statistics); not checked against "
            f"--env.action_space={env_cfg.action_space}"
        )
    if needs.task and needs.task != env_cfg.task:
        warnings.append(
            f"{ckpt} was trained on task {needs.task!r} (from {needs.task_source}), but it is evaluated on "
            f"--env.task={env_cfg.task}. Pass --env.task={needs.task} unless that is what you want."
        )
    if needs.episode_length and needs.episode_length != env_cfg.episode_length:
        warnings.append(
            f"{ckpt} learnt from demos recorded with a {needs.episode_length}-step limit (the training "
            f"dataset's {RECORDING_INFO}), but the env stops at {env_cfg.episode_length or 'the task default'}. "
            f"Pass --env.episode_length={needs.episode_length} unless that is what you want."
        )
    return errors, warnings


def check_checkpoint_env(path: str | Path, env_cfg: Any) -> CheckpointNeeds:
    """Raise ``EnvMismatchError`` (all errors, one per line) or log the warnings; returns what was read."""
    needs = read_checkpoint(path)
    errors, warnings = mismatches(needs, env_cfg)
    for warning in warnings:
        logger.warning(warning)
    if errors:
        raise EnvMismatchError(errors)
    return needs


def check_cli_checkpoint(env_cfg: Any, args: list[str] | None = None) -> None:
    """Check the ``--policy.path`` of the command line (``args``, default ``sys.argv[1:]``) against
    ``env_cfg``, read with LeRobot's public ``parser.get_path_arg`` as LeRobot's own
    ``EvalPipelineConfig`` finds its checkpoint; raises ``EnvMismatchError``. Without a local
    checkpoint (none, or a Hub repo id) there is nothing to read."""
    from lerobot.configs import parser

    policy_path = parser.get_path_arg("policy", args)
    if policy_path and Path(policy_path).is_dir():
        check_checkpoint_env(policy_path, env_cfg)


def _json(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def _cameras(config: dict) -> tuple[str, ...]:
    """The env camera names of the ``observation.images.<name>`` features a policy's config.json reads."""
    prefix = f"{OBS_IMAGES}."
    keys = [key for key in config.get("input_features") or {} if key.startswith(prefix)]
    if config.get("image_key"):  # GHCBC: that camera alone
        keys = [config["image_key"]]
    elif config.get("image_keys"):
        keys = list(config["image_keys"])
    return tuple(key.removeprefix(prefix) for key in keys if key.startswith(prefix))


def _action_space_from_stats(path: Path) -> str | None:
    """``joint`` if the saved action mean is near the state mean, ``ee_pose`` if near the EE-pose mean."""
    from safetensors.numpy import load_file

    for file in sorted(path.glob("policy_*processor*.safetensors")):
        try:
            stats = load_file(str(file))
        except (OSError, ValueError):
            continue
        keys = [f"{k}.mean" for k in (ACTION, OBS_STATE, OBS_EE_POSE)]
        if not all(k in stats for k in keys):
            continue
        action, state, ee = (np.asarray(stats[k], dtype=np.float64)[:7] for k in keys)
        to_joint, to_ee = float(np.abs(action - state).mean()), float(np.abs(action - ee).mean())
        if to_joint < STATS_MARGIN * to_ee:
            return "joint"
        if to_ee < STATS_MARGIN * to_joint:
            return "ee_pose"
    return None


__all__ = [
    "CheckpointNeeds",
    "EnvMismatchError",
    "check_checkpoint_env",
    "check_cli_checkpoint",
    "mismatches",
    "read_checkpoint",
]
