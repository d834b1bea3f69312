"""The deployment loop gives the actions LeRobot's evaluation gives, on the same Sawyer episode.

A tiny GHCBC checkpoint (saved as lerobot-train saves it: `save_pretrained` plus the pre/post
processors) runs one push_button episode through `lerobot.scripts.lerobot_eval.rollout`, set up as
`lerobot-eval` sets it up (`make_env`, `make_policy(env_cfg=...)`, `make_pre_post_processors` with
the eval overrides, `make_env_pre_post_processors`); every observation the env returned and every
action the rollout sent are recorded. The same raw observations, turned into what a robot's
`get_observation()` returns (a float per named motor / pose channel, an HWC uint8 frame per camera)
and then into the dataset's features by `build_dataset_frame`, go step by step through
`lerobot.common.control_utils.predict_action` (what `lerobot-rollout` calls) with a freshly loaded
policy and processors. The actions must agree at every step: the two paths convert images
(uint8 -> float in [0, 1], HWC -> CHW) and states the same way, and GHCBC's per-episode state
(gripper state, reference poses, history FIFO, temporal ensemble) evolves the same under both.

The latent is sampled at inference (the config's default); both loops start from the same torch seed,
so the same draws are made in the same order. The checkpoint's action stats scale the gripper command
and a narrow hysteresis band (0.52 / 0.48 instead of 0.6 / 0.4) make the untrained policy's noisy
gripper command toggle the gripper several times in the episode (3 to 11 toggles over torch seeds
0-13 on one CPU: the count does not hang on one CPU's rounding); its gripper state after every step
is compared as well. Both paths give bit-identical actions (the test allows 1e-5).
"""

from __future__ import annotations

from copy import deepcopy
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

pytestmark = pytest.mark.sim  # about 7 s on a CPU: not slow

TASK = "push_button"
SEED = 1000
TORCH_SEED = 0
# With the paper's 0.6 / 0.4 the command's drift after the first toggle decides whether a second one
# comes (1 to 5 toggles over torch seeds, 1 on some CPUs); a narrow band is crossed by its noise.
NARROW_BAND = {"gripper_close_threshold": 0.52, "gripper_open_threshold": 0.48}


def _env_config():
    from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig

    return SawyerEnvConfig(task=TASK, outcome_log="off")


def _stats() -> dict[str, dict[str, np.ndarray]]:
    """Normaliser statistics shaped like a recorded ee_pose dataset's."""
    from lerobot_ghcbc.constants import ACTION, OBS_EE_POSE, OBS_STATE, OBS_WRIST_IMAGE

    state = np.array([0.0, -1.0, 0.0, 1.0, 0.0, 1.6, 0.0, 0.3], np.float32)
    ee = np.array([0.65, 0.1, 0.2, 0.08, -0.99, 0.0, 0.02, 0.3], np.float32)
    out = {key: {"mean": m, "std": np.full(8, 0.2, np.float32), "min": m - 1, "max": m + 1}
           for key, m in ((OBS_STATE, state), (OBS_EE_POSE, ee), (ACTION, ee + 0.01))}  # fmt: skip
    # A wide gripper-command scale centred near the untrained policy's command, so that it crosses the
    # checkpoint's narrow band several times in the episode: the toggles (history cleared, references
    # moved) are compared too.
    out[ACTION]["mean"][7], out[ACTION]["std"][7] = 2.5, 3.0
    out[OBS_WRIST_IMAGE] = {
        "mean": np.full((3, 1, 1), 0.45, np.float32),
        "std": np.full((3, 1, 1), 0.25, np.float32),
    }
    return out


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory: pytest.TempPathFactory) -> Path:
    import torch
    from lerobot.configs import FeatureType
    from lerobot.envs.utils import env_to_policy_features
    from lerobot.policies.factory import make_pre_post_processors

    from lerobot_ghcbc.policy.configuration_ghcbc import GHCBCConfig
    from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy
    from lerobot_ghcbc.presets import PRESETS

    torch.manual_seed(0)
    feats = env_to_policy_features(_env_config())
    cfg = GHCBCConfig(
        **PRESETS["tiny"], device="cpu", push_to_hub=False, **NARROW_BAND,
        output_features={k: f for k, f in feats.items() if f.type is FeatureType.ACTION},
        input_features={k: f for k, f in feats.items() if f.type is not FeatureType.ACTION},
    )  # fmt: skip
    assert cfg.latent_sample_at_inference and cfg.temporal_ensemble_coeff is not None  # the defaults
    out = tmp_path_factory.mktemp("deploy_vs_eval") / "pretrained_model"
    stats = _stats()
    # lerobot-train's make_policy hands the policy the dataset's stats (the gripper channel's action
    # normalisation, with which GHCBC un-normalises its own gripper commands for the toggle rule).
    GHCBCPolicy(cfg, dataset_stats=stats).save_pretrained(out)
    pre, post = make_pre_post_processors(cfg, dataset_stats=stats)
    pre.save_pretrained(out)
    post.save_pretrained(out)
    return out


def _track_gripper_state(policy) -> list[float]:
    """Wrap `select_action` so the policy's gripper state g_ref after every step is kept."""
    states: list[float] = []
    select = policy.select_action

    def tracking_select_action(batch, **kwargs):
        action = select(batch, **kwargs)
        states.append(float(policy._gripper_state[0]))
        return action

    policy.select_action = tracking_select_action
    return states


def _record_env_io(env) -> dict[str, list]:
    """Wrap the vector env's reset/step so every observation it returns is kept (deep copies)."""
    record: dict[str, list] = {"observations": [], "tasks": []}
    reset, step = env.reset, env.step

    def recording_reset(*args, **kwargs):
        obs, info = reset(*args, **kwargs)
        record["observations"].append(deepcopy(obs))
        record["tasks"].append(list(env.call("task_description")))
        return obs, info

    def recording_step(action):
        obs, *rest = step(action)
        record["observations"].append(deepcopy(obs))
        return (obs, *rest)

    env.reset, env.step = recording_reset, recording_step
    return record


def eval_rollout(checkpoint: Path) -> tuple[np.ndarray, list[dict], str, dict, list[float]]:
    """One episode through lerobot-eval's `rollout`, set up as `eval_main` sets it up."""
    import torch
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.envs.factory import make_env, make_env_pre_post_processors
    from lerobot.policies import make_policy, make_pre_post_processors
    from lerobot.scripts.lerobot_eval import rollout

    env_cfg = _env_config()
    policy_cfg = PreTrainedConfig.from_pretrained(str(checkpoint))
    policy_cfg.pretrained_path = checkpoint  # what lerobot-eval's parser does with --policy.path
    envs = make_env(env_cfg, n_envs=1)
    env = next(iter(next(iter(envs.values())).values()))
    policy = make_policy(cfg=policy_cfg, env_cfg=env_cfg)
    policy.eval()
    preprocessor, postprocessor = make_pre_post_processors(
        policy_cfg=policy_cfg, pretrained_path=str(checkpoint),
        preprocessor_overrides={"device_processor": {"device": "cpu"},
                                "rename_observations_processor": {"rename_map": {}}},
    )  # fmt: skip
    env_preprocessor, env_postprocessor = make_env_pre_post_processors(env_cfg=env_cfg, policy_cfg=policy_cfg)
    record = _record_env_io(env)
    record["gripper_states"] = _track_gripper_state(policy)
    torch.manual_seed(TORCH_SEED)
    try:
        with torch.no_grad():
            data = rollout(
                env=env, policy=policy, env_preprocessor=env_preprocessor, env_postprocessor=env_postprocessor,
                preprocessor=preprocessor, postprocessor=postprocessor, seeds=[SEED], return_observations=True,
            )  # fmt: skip
    finally:
        env.close()
    actions = data["action"][0].numpy()
    assert len(record["tasks"]) == 1 and len(record["observations"]) == len(actions) + 1
    observations = record["observations"][: len(actions)]
    return actions, observations, record["tasks"][0][0], data, record["gripper_states"]


def robot_observation(env_obs: dict) -> dict:
    """What a LeRobot robot's `get_observation()` would hand over for this env observation (batch of
    one): a float per named channel of the state and the EE pose, an HWC uint8 frame per camera."""
    from lerobot_ghcbc.world import ARM_JOINTS, EE_POSE_NAMES

    state, ee_pose = env_obs["agent_pos"][0], env_obs["ee_pose"][0]
    assert state[-1] == ee_pose[-1]  # the one "gripper" channel both vectors name
    values = {name: float(v) for name, v in zip((*ARM_JOINTS, "gripper"), state, strict=True)}
    values |= {name: float(v) for name, v in zip(EE_POSE_NAMES, ee_pose, strict=True)}
    for camera, frame in env_obs["pixels"].items():
        assert frame.dtype == np.uint8 and frame.shape[-1] == 3
        values[camera] = frame[0]
    return values


def deploy_actions(checkpoint: Path, observations: list[dict], task: str) -> tuple[np.ndarray, list[float]]:
    """The observations step by step through `predict_action`, as `lerobot-rollout` drives a robot."""
    import torch
    from lerobot.common.control_utils import predict_action
    from lerobot.policies.factory import make_pre_post_processors
    from lerobot.utils.feature_utils import build_dataset_frame

    from lerobot_ghcbc.constants import OBS_EE_POSE, OBS_IMAGES, OBS_STATE
    from lerobot_ghcbc.datasets.features import sawyer_features
    from lerobot_ghcbc.policy.modeling_ghcbc import GHCBCPolicy

    # The recorded dataset's observation features (what lerobot-rollout builds frames with); the
    # GHCBC annotation columns are the dataset's, not the robot's.
    features = {k: f for k, f in sawyer_features("ee_pose").items()
                if k in (OBS_STATE, OBS_EE_POSE) or k.startswith(f"{OBS_IMAGES}.")}  # fmt: skip
    policy = GHCBCPolicy.from_pretrained(str(checkpoint))
    policy.eval()
    gripper_states = _track_gripper_state(policy)
    preprocessor, postprocessor = make_pre_post_processors(policy.config, pretrained_path=str(checkpoint))
    policy.reset()
    preprocessor.reset()
    postprocessor.reset()
    torch.manual_seed(TORCH_SEED)
    actions = []
    for env_obs in observations:
        frame = build_dataset_frame(features, robot_observation(env_obs), "observation")
        action = predict_action(frame, policy, torch.device("cpu"), preprocessor, postprocessor,
                                use_amp=False, task=task, robot_type="sawyer")  # fmt: skip
        actions.append(action.squeeze(0).numpy())
    return np.stack(actions), gripper_states


@pytest.mark.slow
def test_deploy_loop_matches_lerobot_eval_rollout(checkpoint: Path) -> None:
    import torch
    from lerobot.envs.utils import preprocess_observation

    eval_actions, observations, task, data, eval_gripper = eval_rollout(checkpoint)
    assert eval_actions.shape[1] == 8 and len(eval_actions) > 10 and np.isfinite(eval_actions).all()
    # The recorder saw what the rollout fed its policy (preprocess_observation of each raw observation).
    for t in (0, len(observations) - 1):
        converted = preprocess_observation(deepcopy(observations[t]))
        for key, value in converted.items():
            torch.testing.assert_close(value, data["observation"][key][:, t], rtol=0, atol=0, msg=key)

    actions, gripper = deploy_actions(checkpoint, observations, task)
    assert actions.shape == eval_actions.shape
    # Not a constant policy, and GHCBC's per-episode state is exercised: the gripper toggles.
    assert np.ptp(eval_actions, axis=0).max() > 1e-4
    toggles = int(np.count_nonzero(np.diff([0.0, *eval_gripper])))
    assert toggles >= 2, (
        f"{toggles} gripper toggles in the episode: widen the test's action scale or narrow its band"
    )
    assert gripper == eval_gripper
    for t, (deployed, evaluated) in enumerate(zip(actions, eval_actions, strict=True)):
        np.testing.assert_allclose(deployed, evaluated, rtol=0, atol=1e-5, err_msg=f"step {t}")
