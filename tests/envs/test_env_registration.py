"""The env config: its features and errors; LeRobot's make_env builds async vector envs from it.

(That registration needs no simulator is tested once, in tests/test_packaging.py.)
"""

import pytest


def test_config_features_and_errors() -> None:
    from lerobot.envs.utils import env_to_policy_features

    from lerobot_ghcbc.constants import ACTION, OBS_EE_POSE, OBS_STATE, OBS_WRIST_IMAGE
    from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig

    for action_space in ("ee_pose", "joint"):
        features = env_to_policy_features(SawyerEnvConfig(task="basketball", action_space=action_space))
        assert features[ACTION].shape == (8,) and features[OBS_STATE].shape == (8,)
        assert features[OBS_EE_POSE].shape == (8,) and features[OBS_WRIST_IMAGE].shape == (3, 120, 160)
    from lerobot_ghcbc.errors import GHCBCConfigError

    # GHCBCConfigError, not ValueError: draccus would hide a ValueError from lerobot-eval (errors.py).
    with pytest.raises(GHCBCConfigError, match="push_button"):
        SawyerEnvConfig(task="stack")
    with pytest.raises(GHCBCConfigError, match="joint"):
        SawyerEnvConfig(action_space="cartesian")


@pytest.mark.slow
def test_make_env_with_two_async_workers() -> None:
    pytest.importorskip("mujoco")
    import numpy as np
    from lerobot.envs.factory import make_env

    from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig

    envs = make_env(SawyerEnvConfig(task="push_button", episode_length=4), n_envs=2, use_async_envs=True)
    vec = envs["ghcbc_sawyer"][0]
    try:
        assert type(vec).__name__ == "AsyncVectorEnv"
        obs, info = vec.reset(seed=[0, 1])
        assert obs["pixels"]["wrist"].shape == (2, 120, 160, 3) and obs["agent_pos"].shape == (2, 8)
        assert vec.call("task_description")[0].startswith("push the")
        assert vec.call("render")[0].shape == (240, 320, 3)
        action = np.stack([obs["ee_pose"][i] for i in range(2)])
        action[:, 7] = 0.0
        for _ in range(4):
            obs, _, _, truncated, info = vec.step(action)
        assert truncated.all() and info["is_success"].shape == (2,)
    finally:
        vec.close()
