"""A checkpoint in the wrong env fails before the first episode, naming both sides (issue 13 item 3)."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lerobot_ghcbc.envs.checkpoint_fit import EnvMismatchError, check_checkpoint_env, read_checkpoint
from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig
from lerobot_ghcbc.world import ACTION_NAMES

BIN = Path(sys.executable).parent
ENV = {**os.environ, "MUJOCO_GL": "egl", "HF_HUB_OFFLINE": "1", "WANDB_MODE": "disabled"}


def test_reads_what_the_checkpoint_needs(checkpoint) -> None:
    needs = read_checkpoint(checkpoint("ghcbc", "ee_pose", (32, 40), "push_button"))
    assert (needs.policy_type, needs.action_space, needs.image_size, needs.task) == (
        "ghcbc", "ee_pose", (32, 40), "push_button"
    )  # fmt: skip
    assert "training dataset" in needs.action_source and "ghcbc_recording" in needs.task_source


@pytest.mark.parametrize("space", ["joint", "ee_pose"])
def test_action_space_from_the_normaliser_stats_when_the_dataset_is_gone(checkpoint, space: str) -> None:
    # LeRobot's ACT, trained by lerobot-train: no action names of its own; the dataset moved away.
    needs = read_checkpoint(checkpoint("act", space, dataset_task=None))
    assert needs.policy_type == "act"
    assert needs.action_space == space and "normaliser" in needs.action_source


def test_action_feature_names_in_config_json_win(checkpoint) -> None:
    path = checkpoint("ghcbc", "ee_pose", dataset_task=None, with_stats=False)
    assert read_checkpoint(path).action_space is None
    config = json.loads((path / "config.json").read_text())
    (path / "config.json").write_text(
        json.dumps({**config, "action_feature_names": list(ACTION_NAMES["joint"])})
    )
    needs = read_checkpoint(path)
    assert (needs.action_space, needs.action_source) == ("joint", "config.json action_feature_names")


def test_image_size_is_read_from_any_camera(checkpoint) -> None:
    """A checkpoint without a wrist camera (external only) still names its image size."""
    path = checkpoint("ghcbc", "ee_pose", (32, 40))
    config = json.loads((path / "config.json").read_text())
    features = config["input_features"]
    features["observation.images.external"] = features.pop("observation.images.wrist")
    (path / "config.json").write_text(json.dumps(config))
    needs = read_checkpoint(path)
    assert needs.image_size == (32, 40) and "observation.images.external" in needs.image_source
    assert needs.cameras == ("external",)


@pytest.mark.parametrize(
    ("kind", "ckpt_space", "env", "message"),
    [
        (
            "ghcbc",
            "ee_pose",
            {"action_space": "joint"},
            "outputs ee_pose actions .* --env.action_space=joint",
        ),
        ("act", "joint", {"action_space": "ee_pose"}, "outputs joint actions .* --env.action_space=ee_pose"),
        (
            "ghcbc",
            "ee_pose",
            {"action_space": "ee_pose", "image_height": 120, "image_width": 160},
            "takes 32 x 40 images .* renders 120 x 160 .* --env.image_height=32 --env.image_width=40",
        ),
    ],
)
def test_mismatch_names_both_sides(checkpoint, kind: str, ckpt_space: str, env: dict, message: str) -> None:
    path = checkpoint(kind, ckpt_space)
    cfg = SawyerEnvConfig(task="push_button", **{"image_height": 32, "image_width": 40, **env})
    with pytest.raises(EnvMismatchError, match=message):
        check_checkpoint_env(path, cfg)


def test_matching_env_passes_and_another_task_warns(checkpoint, caplog: pytest.LogCaptureFixture) -> None:
    path = checkpoint("act", "joint", dataset_task="sort")
    fits = SawyerEnvConfig(task="sort", action_space="joint", image_height=32, image_width=40)
    with caplog.at_level(logging.WARNING):
        check_checkpoint_env(path, fits)
    assert not caplog.records
    with caplog.at_level(logging.WARNING):
        check_checkpoint_env(
            path, SawyerEnvConfig(task="push_button", action_space="joint", image_height=32, image_width=40)
        )
    assert "trained on task 'sort'" in caplog.text and "--env.task=push_button" in caplog.text


def test_demos_of_a_longer_episode_warn_until_the_env_runs_as_long(
    checkpoint, caplog: pytest.LogCaptureFixture
) -> None:
    path = checkpoint("ghcbc", "ee_pose", dataset_task="sort")
    recording = json.loads(next(path.parent.rglob("ghcbc_recording.json")).read_text())
    next(path.parent.rglob("ghcbc_recording.json")).write_text(
        json.dumps({**recording, "episode_length": 240})
    )
    assert read_checkpoint(path).episode_length == 240
    env = {"task": "sort", "action_space": "ee_pose", "image_height": 32, "image_width": 40}
    with caplog.at_level(logging.WARNING):
        check_checkpoint_env(path, SawyerEnvConfig(**env))
    assert "240-step limit" in caplog.text and "--env.episode_length=240" in caplog.text
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        check_checkpoint_env(path, SawyerEnvConfig(**env, episode_length=240))
    assert not caplog.records


def test_the_env_config_refuses_the_command_line_checkpoint(checkpoint, monkeypatch) -> None:
    """The check runs when the env config is built (parse time), reading --policy.path from argv."""
    path = checkpoint("ghcbc", "ee_pose")
    monkeypatch.setattr(sys, "argv", ["lerobot-eval", f"--policy.path={path}"])
    with pytest.raises(EnvMismatchError, match="outputs ee_pose actions"):
        SawyerEnvConfig(task="push_button", action_space="joint", image_height=32, image_width=40)
    SawyerEnvConfig(
        task="push_button", action_space="joint", image_height=32, image_width=40, check_checkpoint=False
    )


@pytest.mark.parametrize(
    ("kind", "ckpt_space", "flags", "message"),
    [
        (
            "ghcbc",
            "ee_pose",
            ["--env.action_space=joint", "--env.image_height=32", "--env.image_width=40"],
            "outputs ee_pose actions",
        ),
        (
            "act",
            "joint",
            ["--env.action_space=ee_pose", "--env.image_height=32", "--env.image_width=40"],
            "outputs joint actions",
        ),
        ("ghcbc", "ee_pose", ["--env.action_space=ee_pose"], "takes 32 x 40 images"),
    ],
)
@pytest.mark.slow
def test_lerobot_eval_exits_before_the_first_episode(
    checkpoint, tmp_path: Path, kind: str, ckpt_space: str, flags: list[str], message: str
) -> None:
    out = tmp_path / "eval"
    proc = subprocess.run(
        [str(BIN / "lerobot-eval"), f"--policy.path={checkpoint(kind, ckpt_space)}", "--policy.device=cpu",
         "--env.type=ghcbc_sawyer", "--env.task=push_button", *flags, "--eval.n_episodes=1",
         "--eval.batch_size=1", f"--output_dir={out}"],
        capture_output=True, text=True, env=ENV, timeout=300,
    )  # fmt: skip
    # Refused while LeRobot parses the command line: its parser prints `error: ...` and exits 1.
    assert proc.returncode == 1, proc.stderr[-3000:]
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("error: checkpoint ") and message in last, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    assert not (out / "eval_info.json").exists() and not (out / "videos").exists()
