"""Image size as a knob of the whole pipeline (issue 11 item 3): env, env config, recorder, dataset features."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

from lerobot.envs.utils import env_to_policy_features

from lerobot_ghcbc.constants import OBS_WRIST_IMAGE, WRIST_CAMERA
from lerobot_ghcbc.datasets.features import sawyer_features
from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig
from lerobot_ghcbc.errors import GHCBCConfigError
from lerobot_ghcbc.world import WRIST_IMAGE_SIZE


def test_default_is_the_papers_120_x_160() -> None:
    assert WRIST_IMAGE_SIZE == (120, 160)
    assert SawyerEnvConfig().features[WRIST_CAMERA].shape == (120, 160, 3)
    assert sawyer_features("joint")[OBS_WRIST_IMAGE]["shape"] == (120, 160, 3)


@pytest.mark.parametrize("size", [(64, 80), (256, 400)])  # 400 > the MJCF's 320-pixel offscreen buffer
def test_env_config_renders_and_declares_its_size(size: tuple[int, int]) -> None:
    cfg = SawyerEnvConfig(task="push_button", image_height=size[0], image_width=size[1], episode_length=2)
    assert env_to_policy_features(cfg)[OBS_WRIST_IMAGE].shape == (3, *size)
    vec = cfg.create_envs(n_envs=1)["ghcbc_sawyer"][0]
    try:
        obs, _ = vec.reset(seed=0)
        assert obs["pixels"][WRIST_CAMERA].shape == (1, *size, 3)
        assert vec.single_observation_space["pixels"][WRIST_CAMERA].shape == (*size, 3)
    finally:
        vec.close()


def test_bad_size_names_the_fields() -> None:
    # GHCBCConfigError, not ValueError: draccus would hide a ValueError from lerobot-eval (errors.py).
    with pytest.raises(
        GHCBCConfigError, match=r"--env\.image_height, --env\.image_width must be two integers >= 8"
    ):
        SawyerEnvConfig(image_height=4)


@pytest.mark.slow
def test_recorder_writes_the_size_it_is_given(tmp_path: Path) -> None:
    from lerobot.datasets import LeRobotDataset

    from lerobot_ghcbc.datasets.record import RECORDING_INFO, main

    root = tmp_path / "demos"
    argv = ["--task", "push_button", "--num-episodes", "1", "--root", str(root), "--image-size", "64", "80"]
    assert main([*argv, "--no-progress"]) == 0
    dataset = LeRobotDataset("local/x", root=root, video_backend="pyav")
    assert tuple(dataset.meta.features[OBS_WRIST_IMAGE]["shape"]) == (64, 80, 3)
    assert tuple(dataset[0][OBS_WRIST_IMAGE].shape) == (3, 64, 80)
    assert json.loads((root / RECORDING_INFO).read_text())["image_size"] == [64, 80]
