"""The external camera as an option of the env, the env config, the recorder and the checkpoint check."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

from lerobot.datasets.lerobot_dataset import LeRobotDataset
from lerobot.envs.utils import env_to_policy_features

from lerobot_ghcbc.constants import OBS_WRIST_IMAGE, RECORDING_INFO, WRIST_CAMERA
from lerobot_ghcbc.datasets.record import RecordConfig, main, record
from lerobot_ghcbc.envs.checkpoint_fit import EnvMismatchError, check_checkpoint_env
from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig
from lerobot_ghcbc.envs.sawyer_env import SawyerEnv
from lerobot_ghcbc.errors import GHCBCConfigError

EXTERNAL = "external"
OBS_EXTERNAL_IMAGE = "observation.images.external"
BOTH = (WRIST_CAMERA, EXTERNAL)


@pytest.mark.parametrize("size", [None, (64, 80)])
def test_the_env_renders_both_cameras_with_the_declared_shapes(size) -> None:
    env = SawyerEnv(task="push_button", cameras=BOTH, image_size=size)
    try:
        obs, _ = env.reset(seed=0)
        expected = (*(size or (120, 160)), 3)
        assert list(obs["pixels"]) == list(BOTH)
        for name in BOTH:
            assert obs["pixels"][name].shape == expected and obs["pixels"][name].dtype == np.uint8
            assert env.observation_space["pixels"][name].shape == expected
        assert env.observation_space.contains(obs)
        assert not np.array_equal(obs["pixels"][WRIST_CAMERA], obs["pixels"][EXTERNAL])
        # Renderers are made on the first observation (in the worker), one per camera.
        assert set(env._camera_renderers) == set(BOTH)
        default = SawyerEnv(task="push_button", image_size=size)
        wrist_only, _ = default.reset(seed=0)
        default.close()
        assert list(wrist_only["pixels"]) == [WRIST_CAMERA]
        np.testing.assert_array_equal(wrist_only["pixels"][WRIST_CAMERA], obs["pixels"][WRIST_CAMERA])
    finally:
        env.close()


def test_the_env_config_declares_and_renders_the_external_camera() -> None:
    assert list(env_to_policy_features(SawyerEnvConfig())) == [
        "action", OBS_WRIST_IMAGE, "observation.state", "observation.ee_pose"
    ]  # fmt: skip
    cfg = SawyerEnvConfig(task="push_button", cameras="wrist,external", image_height=64, image_width=80)
    features = env_to_policy_features(cfg)
    assert features[OBS_WRIST_IMAGE].shape == features[OBS_EXTERNAL_IMAGE].shape == (3, 64, 80)
    vec = cfg.create_envs(n_envs=1)["ghcbc_sawyer"][0]
    try:
        obs, _ = vec.reset(seed=0)
        for name in BOTH:
            assert obs["pixels"][name].shape == (1, 64, 80, 3)
    finally:
        vec.close()


@pytest.mark.parametrize("value", ["wrist,top", "wrist,wrist", "", "wrist,"])
def test_bad_cameras_are_one_line_naming_the_flag(value: str) -> None:
    with pytest.raises(GHCBCConfigError) as error:
        SawyerEnvConfig(cameras=value)
    assert "--env.cameras" in str(error.value) and "\n" not in str(error.value)
    with pytest.raises(ValueError, match="cameras"):
        SawyerEnv(cameras=value)


@pytest.mark.slow
def test_the_recorder_writes_one_video_per_camera(tmp_path: Path) -> None:
    root = tmp_path / "two_cameras"
    cfg = RecordConfig(
        task="push_button",
        root=root,
        num_episodes=1,
        cameras="wrist,external",
        image_size=(64, 80),
        progress=False,
    )
    record(cfg)
    videos = {path.parent.parent.name for path in (root / "videos").rglob("*.mp4")}
    assert videos == {OBS_WRIST_IMAGE, OBS_EXTERNAL_IMAGE}
    assert json.loads((root / RECORDING_INFO).read_text())["cameras"] == list(BOTH)
    dataset = LeRobotDataset(cfg.repo_id, root=root, video_backend="pyav")
    item = dataset[0]
    assert item[OBS_WRIST_IMAGE].shape == item[OBS_EXTERNAL_IMAGE].shape == (3, 64, 80)


def test_the_recorder_refuses_a_bad_camera_in_one_line(tmp_path: Path, capsys) -> None:
    code = main(["--task", "push_button", "--root", str(tmp_path / "x"), "--cameras", "wrist,top"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and "--cameras 'top' is unknown" in err[0]


def test_a_checkpoint_reading_the_external_camera_needs_it_rendered(tmp_path: Path) -> None:
    image = {"type": "VISUAL", "shape": [3, 120, 160]}
    config = {"type": "ghcbc", "input_features": {OBS_WRIST_IMAGE: image, OBS_EXTERNAL_IMAGE: image}}
    (tmp_path / "config.json").write_text(json.dumps(config))
    with pytest.raises(EnvMismatchError, match=r"--env\.cameras=wrist,external"):
        check_checkpoint_env(tmp_path, SawyerEnvConfig())
    check_checkpoint_env(tmp_path, SawyerEnvConfig(cameras="wrist,external"))
    # image_key, the single-camera field: that camera alone is needed.
    (tmp_path / "config.json").write_text(json.dumps({**config, "image_key": OBS_WRIST_IMAGE}))
    check_checkpoint_env(tmp_path, SawyerEnvConfig())
