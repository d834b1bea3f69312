"""LeRobot env config ``ghcbc_sawyer`` (``--env.type=ghcbc_sawyer --env.task=sort``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig

from lerobot_ghcbc.constants import (
    ACTION,
    ACTION_SPACES,
    ENV_TYPE,
    GYM_NAMESPACE,
    OBS_EE_POSE,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    TASKS,
    WRIST_CAMERA,
)
from lerobot_ghcbc.errors import surface_config_errors


def _make_env(task: str, kwargs: dict) -> gym.Env:
    """Module-level so async workers unpickle it by reference, which imports (and registers) us."""
    from lerobot_ghcbc.envs import gym_id, register

    register()
    return gym.make(gym_id(task), disable_env_checker=True, **kwargs)


@EnvConfig.register_subclass(ENV_TYPE)
@dataclass
class SawyerEnvConfig(EnvConfig):
    """The MuJoCo Sawyer world with the paper's three tasks.

    Fields:
        task: ``sort``, ``push_button`` or ``basketball``.
        fps: control rate, Hz (fixed by the env at 20; kept for LeRobot's video writer).
        action_space: ``ee_pose`` (TCP xyz + quat x y z w + gripper) or ``joint`` (7 joint targets + gripper).
        lighting: ``default`` (cheap, one light) or ``shadows`` (three shadow-casting lights, as in the paper).
        episode_length: truncation in env steps; ``None`` uses the per-task default (sawyer_env.STEP_LIMITS).
    """

    task: str | None = "sort"
    fps: int = 20
    action_space: str = "ee_pose"
    lighting: str = "default"
    episode_length: int | None = None
    features: dict[str, PolicyFeature] = field(
        default_factory=lambda: {
            ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(8,)),
            WRIST_CAMERA: PolicyFeature(type=FeatureType.VISUAL, shape=(120, 160, 3)),
            "agent_pos": PolicyFeature(type=FeatureType.STATE, shape=(8,)),
            "ee_pose": PolicyFeature(type=FeatureType.STATE, shape=(8,)),
        }
    )
    features_map: dict[str, str] = field(
        default_factory=lambda: {
            ACTION: ACTION,
            WRIST_CAMERA: OBS_WRIST_IMAGE,
            "agent_pos": OBS_STATE,
            "ee_pose": OBS_EE_POSE,
        }
    )

    @surface_config_errors("env")
    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise ValueError(f"env.task={self.task!r} is unknown; valid choices: {list(TASKS)}")
        if self.action_space not in ACTION_SPACES:
            raise ValueError(
                f"env.action_space={self.action_space!r} is unknown; valid choices: {list(ACTION_SPACES)}"
            )
        if self.fps != 20:
            raise ValueError("env.fps is fixed at 20 (the env's control rate, dt = 0.05 s); leave it at 20")
        if self.episode_length is not None and self.episode_length < 1:
            raise ValueError(
                f"env.episode_length={self.episode_length} must be >= 1 env steps, or null for the task's default"
            )

    @property
    def package_name(self) -> str:
        return "lerobot_ghcbc"

    @property
    def gym_id(self) -> str:
        return f"{GYM_NAMESPACE}/{self.task}-v0"

    @property
    def gym_kwargs(self) -> dict:
        return {
            "action_space": self.action_space,
            "lighting": self.lighting,
            "max_episode_steps": self.episode_length,
            "render_mode": "rgb_array",
        }

    def create_envs(
        self, n_envs: int, use_async_envs: bool = False
    ) -> dict[str, dict[int, gym.vector.VectorEnv]]:
        """``{ENV_TYPE: {0: VectorEnv}}`` like the stock method, with a picklable env factory."""
        from functools import partial

        from gymnasium.vector import AutoresetMode

        env_fns = [partial(_make_env, self.task, self.gym_kwargs) for _ in range(n_envs)]
        if use_async_envs and n_envs > 1:
            vec = gym.vector.AsyncVectorEnv(
                env_fns, autoreset_mode=AutoresetMode.SAME_STEP, context="forkserver"
            )
        else:
            vec = gym.vector.SyncVectorEnv(env_fns, autoreset_mode=AutoresetMode.SAME_STEP)
        return {self.type: {0: vec}}
