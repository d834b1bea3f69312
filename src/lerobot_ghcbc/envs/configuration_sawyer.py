"""LeRobot env config ``ghcbc_sawyer`` (``--env.type=ghcbc_sawyer --env.task=sort``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import gymnasium as gym
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig

from lerobot_ghcbc.constants import (
    ACTION,
    ENV_TYPE,
    OBS_EE_POSE,
    OBS_IMAGES,
    OBS_STATE,
    OBS_WRIST_IMAGE,
    WRIST_CAMERA,
)
from lerobot_ghcbc.envs.checkpoint_fit import check_cli_checkpoint
from lerobot_ghcbc.envs.outcomes import OUTCOMES_FILE
from lerobot_ghcbc.envs.perturbations import check_image_size, check_world_options
from lerobot_ghcbc.envs.registration import gym_id, register_gym_ids
from lerobot_ghcbc.errors import config_errors
from lerobot_ghcbc.world import (
    ACTION_DIM,
    ACTION_SPACES,
    CAMERAS,
    EE_POSE_DIM,
    LIGHTINGS,
    STATE_DIM,
    TASKS,
    WRIST_IMAGE_SIZE,
    check_choice,
    parse_cameras,
)


def _make_env(task: str, kwargs: dict) -> gym.Env:
    """Module-level so async workers unpickle it by reference, which imports (and registers) us.

    Built directly rather than with ``gym.make(..., max_episode_steps=N)``: that would add a TimeLimit
    wrapper that ends episodes behind the env's back, before the env reports their outcome. The env
    truncates itself at ``max_episode_steps``.
    """
    from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

    register_gym_ids()
    return SawyerEnv(task=task, **kwargs)


@EnvConfig.register_subclass(ENV_TYPE)
@dataclass
class SawyerEnvConfig(EnvConfig):
    """The MuJoCo Sawyer world with the paper's three tasks.

    Fields:
        task: ``sort``, ``push_button`` or ``basketball``.
        fps: control rate, Hz (fixed by the env at 20; kept for LeRobot's video writer).
        action_space: ``ee_pose`` (TCP xyz + quat x y z w + gripper) or ``joint`` (7 joint targets + gripper).
        lighting: ``default`` (cheap, one light) or ``shadows`` (three shadow-casting lights, as in the paper);
            robustness variants ``brighter``, ``dimmer``, ``side`` (the default light from another direction).
        episode_length: truncation in env steps; ``None`` uses the per-task default (sawyer_env.STEP_LIMITS).
        image_height, image_width: image size of every camera, pixels (default: the paper's 120 x 160). It
            must be the size the evaluated checkpoint was trained on (checked before the first episode).
        cameras: the observation cameras, comma-separated: ``wrist`` (default, the paper's) and/or
            ``external`` (the fixed view of docs/images/tasks.png); ``pixels.<name>`` ->
            ``observation.images.<name>``.
        distractor_colours: ``seen`` or ``unseen`` (task-irrelevant colours from a palette no demo shows;
            sort and push_button).
        camera_jitter_mm, camera_jitter_deg: per-episode offset of the wrist camera's mount, exactly this
            large in a random direction (0 = off).
        table_texture: ``default``, ``plain`` or ``contrast``.
        outcome_log: where each episode's outcome (``success`` or its failure category) goes, one JSON
            line per episode: ``auto`` (``<--output_dir>/outcomes.jsonl`` under ``lerobot-eval
            --policy.path=... --output_dir=...``, else nowhere), ``off``, or a file path.
        check_checkpoint: under ``lerobot-eval --policy.path=CKPT``, refuse the command line (while
            LeRobot parses it, so before the policy or any env exists) when CKPT was trained for
            another action space or image size, and warn for another task
            (:mod:`lerobot_ghcbc.envs.checkpoint_fit`).
    """

    task: str | None = "sort"
    fps: int = 20
    action_space: str = "ee_pose"
    lighting: str = "default"
    episode_length: int | None = None
    image_height: int = WRIST_IMAGE_SIZE[0]
    image_width: int = WRIST_IMAGE_SIZE[1]
    distractor_colours: str = "seen"
    camera_jitter_mm: float = 0.0
    camera_jitter_deg: float = 0.0
    table_texture: str = "default"
    outcome_log: str = "auto"
    check_checkpoint: bool = True
    cameras: str = WRIST_CAMERA
    features: dict[str, PolicyFeature] = field(
        default_factory=lambda: {
            ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(ACTION_DIM,)),
            WRIST_CAMERA: PolicyFeature(type=FeatureType.VISUAL, shape=(*WRIST_IMAGE_SIZE, 3)),
            "agent_pos": PolicyFeature(type=FeatureType.STATE, shape=(STATE_DIM,)),
            "ee_pose": PolicyFeature(type=FeatureType.STATE, shape=(EE_POSE_DIM,)),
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

    @config_errors("env")
    def __post_init__(self) -> None:
        check_choice("env.task", self.task, TASKS)
        check_choice("env.action_space", self.action_space, ACTION_SPACES)
        check_choice("env.lighting", self.lighting, LIGHTINGS)
        if self.fps != 20:
            raise ValueError("env.fps is fixed at 20 (the env's control rate, dt = 0.05 s); leave it at 20")
        if self.episode_length is not None and self.episode_length < 1:
            raise ValueError(
                f"env.episode_length={self.episode_length} must be >= 1 env steps, or null for the task's default"
            )
        size = check_image_size((self.image_height, self.image_width), "env.image_height, env.image_width")
        check_world_options(
            self.task,
            self.distractor_colours,
            self.camera_jitter_mm,
            self.camera_jitter_deg,
            self.table_texture,
            prefix="env.",
        )
        cameras = parse_cameras("env.cameras", self.cameras)
        self.cameras = ",".join(cameras)
        # The features follow the cameras and the image size, so LeRobot builds (and checks) policies
        # for what is rendered.
        for name in set(CAMERAS) - set(cameras):
            self.features.pop(name, None)
            self.features_map.pop(name, None)
        for name in cameras:  # in place where present (the wrist camera keeps its position)
            self.features[name] = PolicyFeature(type=FeatureType.VISUAL, shape=(*size, 3))
            self.features_map[name] = f"{OBS_IMAGES}.{name}"
        if self.check_checkpoint:
            # At parse time, the one point where an error is a line of lerobot-eval's output rather
            # than a traceback; the fields are final here.
            check_cli_checkpoint(self)

    @property
    def image_size(self) -> tuple[int, int]:
        return self.image_height, self.image_width

    @property
    def camera_names(self) -> tuple[str, ...]:
        """``cameras`` as a tuple of names."""
        return tuple(self.cameras.split(","))

    @property
    def package_name(self) -> str:
        return "lerobot_ghcbc"

    @property
    def gym_id(self) -> str:
        return gym_id(self.task)

    @property
    def gym_kwargs(self) -> dict:
        return {
            "action_space": self.action_space,
            "lighting": self.lighting,
            "max_episode_steps": self.episode_length,
            "render_mode": "rgb_array",
            "image_size": self.image_size,
            "distractor_colours": self.distractor_colours,
            "camera_jitter_mm": self.camera_jitter_mm,
            "camera_jitter_deg": self.camera_jitter_deg,
            "table_texture": self.table_texture,
            "cameras": self.camera_names,
        }

    def resolved_outcome_log(self) -> Path | None:
        """The file ``outcome_log`` names (``auto``: ``outcomes.jsonl`` in lerobot-eval's ``--output_dir``)."""
        if self.outcome_log == "off":
            return None
        if self.outcome_log != "auto":
            return Path(self.outcome_log)
        from lerobot.configs import parser

        # The same command-line reading LeRobot's EvalPipelineConfig does to find the checkpoint.
        output_dir = parser.parse_arg("output_dir")
        if output_dir and parser.get_path_arg("policy"):
            return Path(output_dir) / OUTCOMES_FILE
        return None

    def create_envs(
        self, n_envs: int, use_async_envs: bool = False
    ) -> dict[str, dict[int, gym.vector.VectorEnv]]:
        """``{ENV_TYPE: {0: VectorEnv}}`` like the stock method, with a picklable env factory.

        Before any env exists: starts a fresh outcome log (``outcome_log``). The checkpoint on
        lerobot-eval's command line was checked against this env when the config was parsed.
        """
        from functools import partial

        from gymnasium.vector import AutoresetMode

        kwargs = dict(self.gym_kwargs)
        log = self.resolved_outcome_log()
        if log is not None:
            log.parent.mkdir(parents=True, exist_ok=True)
            log.write_text("")  # one evaluation per file: the workers append to it
            kwargs["outcome_log"] = str(log)
        env_fns = [partial(_make_env, self.task, kwargs) for _ in range(n_envs)]
        if use_async_envs and n_envs > 1:
            vec = gym.vector.AsyncVectorEnv(
                env_fns, autoreset_mode=AutoresetMode.SAME_STEP, context="forkserver"
            )
        else:
            vec = gym.vector.SyncVectorEnv(env_fns, autoreset_mode=AutoresetMode.SAME_STEP)
        return {self.type: {0: vec}}
