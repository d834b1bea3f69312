"""The Sawyer world as a gymnasium env: wrist-camera (optionally also external-camera) observations,
joint or end-effector actions.

Control at 20 Hz (the authors' DT = 0.05 s): each step sets position-servo targets and advances
25 physics steps of 2 ms. See docs/env.md for the spaces, clipping rules and privileged state.
"""

from __future__ import annotations

import json
from importlib.resources import files
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from lerobot_ghcbc.constants import WRIST_CAMERA
from lerobot_ghcbc.envs.ik import TCP_SITE, SawyerIK
from lerobot_ghcbc.envs.outcomes import SUCCESS
from lerobot_ghcbc.envs.perturbations import (
    LIGHT_VARIANTS,
    CameraJitter,
    apply_light_variant,
    apply_table_texture,
    check_image_size,
    check_world_options,
)
from lerobot_ghcbc.envs.tasks.base import Task
from lerobot_ghcbc.envs.tasks.basketball import BasketballTask
from lerobot_ghcbc.envs.tasks.push_button import PushButtonTask
from lerobot_ghcbc.envs.tasks.sort import SortTask
from lerobot_ghcbc.quaternion import wxyz_to_xyzw, xyzw_to_wxyz
from lerobot_ghcbc.world import (
    ACTION_SPACES,
    ARM_JOINTS,
    DEFAULT_CAMERAS,
    FINGER_JOINTS,
    HOME_KEYFRAME,
    HOME_Q,
    LIGHTINGS,
    MJCF_PACKAGE,
    TASKS,
    WRIST_IMAGE_SIZE,
    check_choice,
    parse_cameras,
)

TASK_CLASSES: dict[str, type[Task]] = {t.name: t for t in (SortTask, PushButtonTask, BasketballTask)}
STEP_LIMITS: dict[str, int] = {name: cls.step_limit for name, cls in TASK_CLASSES.items()}
CONTROL_DT = 0.05  # s, 20 Hz
# TCP orientation (x, y, z, w) at HOME_Q, the MJCF `home` keyframe: pointing down, rotated pi about the
# horizontal axis at -85 deg.
# Observed EE quaternions are signed into its hemisphere (`canonical_quat`); w ~ 0 here, so a w >= 0
# rule would flip the sign back and forth during top-down grasps.
HOME_EE_QUAT = np.array([np.sin(np.deg2rad(5.0)), -np.cos(np.deg2rad(5.0)), 0.0, 0.0])
FINGER_STROKE = 0.045  # m per finger; gripper command 1 -> both fingers at the full stroke
RENDER_SHAPE = (240, 320)
# EE action bounds (m, robot base frame): the table's reachable workspace with margin.
EE_LOW = np.array([0.1, -0.7, -0.05])
EE_HIGH = np.array([1.1, 0.8, 0.9])


class SawyerEnv(gym.Env):
    """Sawyer with a parallel gripper and a wrist camera on one of the paper's tasks.

    Args:
        task: one of ``lerobot_ghcbc.world.TASKS``.
        action_space: ``"joint"`` (7 absolute joint targets, rad, + gripper command in [0, 1]) or
            ``"ee_pose"`` (TCP xyz, m, + quaternion x y z w + gripper command), converted by mink IK.
        lighting: ``"default"`` (one light, no shadows, fast) or ``"shadows"`` (three shadow-casting
            lights, as in the paper).
        render_mode: only ``"rgb_array"``: ``render()`` returns the external view (240 x 320).
        max_episode_steps: truncation limit; defaults to ``STEP_LIMITS[task]``.
        image_size: (height, width) of the observation images; defaults to ``world.WRIST_IMAGE_SIZE`` (120, 160).
        cameras: the observation cameras, names of ``world.CAMERAS`` (a tuple or ``"wrist,external"``):
            ``pixels[name]`` for each, all of ``image_size``; default the wrist camera alone.

    Robustness options (``envs/perturbations.py``; the defaults leave the world untouched):
        lighting: also ``"brighter"``, ``"dimmer"``, ``"side"`` (the default light from another direction).
        distractor_colours: ``"unseen"`` draws the task-irrelevant colours (sort: distractor blocks and
            the other box; push_button: the button) from colours no demo shows.
        camera_jitter_mm, camera_jitter_deg: per-episode offset of the wrist camera's mount, of exactly
            this size in a random direction (0 = off).
        table_texture: ``"plain"`` or ``"contrast"`` instead of the default checker.
        outcome_log: a JSON-lines file; each episode that starts from a seeded (or LeRobot
            new-rollout) reset appends ``{"seed", "task", "outcome", ...}`` when it ends, so an
            evaluation's failure categories can be read after ``lerobot-eval`` (which keeps only
            success). ``info["outcome"]`` at the episode's last step holds the same category.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": round(1 / CONTROL_DT)}

    def __init__(
        self,
        task: str = "sort",
        action_space: str = "ee_pose",
        lighting: str = "default",
        render_mode: str | None = "rgb_array",
        max_episode_steps: int | None = None,
        image_size: tuple[int, int] | None = None,
        distractor_colours: str = "seen",
        camera_jitter_mm: float = 0.0,
        camera_jitter_deg: float = 0.0,
        table_texture: str = "default",
        outcome_log: str | Path | None = None,
        cameras: str | tuple[str, ...] = DEFAULT_CAMERAS,
    ) -> None:
        check_choice("task", task, TASKS)
        check_choice("action_space", action_space, ACTION_SPACES)
        check_choice("lighting", lighting, LIGHTINGS)
        check_choice("render_mode", render_mode, ("rgb_array", None))
        check_world_options(task, distractor_colours, camera_jitter_mm, camera_jitter_deg, table_texture)
        self.image_size = check_image_size(image_size or WRIST_IMAGE_SIZE)
        self.cameras = parse_cameras("cameras", cameras)
        self.task = task
        self.action_space_name = action_space
        self.lighting = lighting
        self.render_mode = render_mode
        self.control_dt = CONTROL_DT
        self._max_episode_steps = int(max_episode_steps or STEP_LIMITS[task])

        path = files(MJCF_PACKAGE) / TASK_CLASSES[task].xml
        self.model = mujoco.MjModel.from_xml_path(str(path))
        self.data = mujoco.MjData(self.model)
        self._n_substeps = round(CONTROL_DT / self.model.opt.timestep)
        self._apply_lighting()
        apply_table_texture(self.model, table_texture)  # before any renderer uploads the textures
        self._camera_jitter = CameraJitter(self.model, WRIST_CAMERA, camera_jitter_mm, camera_jitter_deg)
        # The offscreen buffer (MJCF: 320 x 240) must hold the wrist image.
        glob = self.model.vis.global_
        glob.offheight, glob.offwidth = (
            max(glob.offheight, self.image_size[0]),
            max(glob.offwidth, self.image_size[1]),
        )
        self._task = TASK_CLASSES[task](self.model, unseen_colours=distractor_colours == "unseen")
        self.conditions = {
            "lighting": lighting,
            "distractor_colours": distractor_colours,
            "camera_jitter_mm": float(camera_jitter_mm),
            "camera_jitter_deg": float(camera_jitter_deg),
            "table_texture": table_texture,
            "image_size": list(self.image_size),
        }
        self._outcome_log = Path(outcome_log) if outcome_log else None
        self._seed: int | None = None
        self._logged_episode = False  # whether the running episode's outcome goes to the log
        self._arm_qpos = np.array([self.model.joint(j).qposadr[0] for j in ARM_JOINTS])
        self._finger_qpos = np.array([self.model.joint(f).qposadr[0] for f in FINGER_JOINTS])
        self._home_key = self.model.key(HOME_KEYFRAME).id
        self._ik = SawyerIK(HOME_Q) if action_space == "ee_pose" else None
        # Created on first use, so inside the worker process (worker-safe): one per observation
        # camera at image_size, and the video view of render().
        self._camera_renderers: dict[str, mujoco.Renderer] = {}
        self._external_renderer: mujoco.Renderer | None = None

        jnt_range = np.array([self.model.joint(j).range for j in ARM_JOINTS])
        self._joint_low = np.r_[jnt_range[:, 0], 0.0].astype(np.float32)
        self._joint_high = np.r_[jnt_range[:, 1], 1.0].astype(np.float32)
        if action_space == "joint":
            low, high = self._joint_low, self._joint_high
        else:
            low = np.r_[EE_LOW, -np.ones(4), 0.0].astype(np.float32)
            high = np.r_[EE_HIGH, np.ones(4), 1.0].astype(np.float32)
        self.action_space = spaces.Box(low, high, dtype=np.float32)
        pose_low = np.r_[np.full(3, -2.0), -np.ones(4), 0.0].astype(np.float32)
        pose_high = np.r_[np.full(3, 2.0), np.ones(4), 1.0].astype(np.float32)
        self.observation_space = spaces.Dict(
            {
                "pixels": spaces.Dict(
                    {name: spaces.Box(0, 255, (*self.image_size, 3), dtype=np.uint8) for name in self.cameras}
                ),
                "agent_pos": spaces.Box(
                    np.r_[jnt_range[:, 0], 0.0].astype(np.float32),
                    np.r_[jnt_range[:, 1], 1.0].astype(np.float32),
                    dtype=np.float32,
                ),
                "ee_pose": spaces.Box(pose_low, pose_high, dtype=np.float32),
            }
        )
        self.task_description = ""
        self._steps = 0

    # -- gymnasium API ---------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[dict, dict]:
        super().reset(seed=seed)
        mujoco.mj_resetDataKeyframe(self.model, self.data, self._home_key)
        self._task.reset(self.data, self.np_random)
        self._camera_jitter.reset(seed)
        mujoco.mj_forward(self.model, self.data)
        self.task_description = self._task.description
        self._steps = 0
        # Gymnasium's autoreset calls reset() bare; LeRobot's rollouts pass seeds or a new-rollout option.
        self._seed = seed
        self._logged_episode = self._outcome_log is not None and (seed is not None or bool(options))
        joint_action = np.r_[HOME_Q, 0.0].astype(np.float32)
        return self._observation(), self._info(joint_action, 0.0, 0.0, False)

    def step(self, action: np.ndarray) -> tuple[dict, float, bool, bool, dict]:
        action = self._validate(action)
        pos_err = rot_err = 0.0
        if self._ik is None:
            joint_action = action
        else:
            quat_xyzw = action[3:7].astype(np.float64)
            q, pos_err, rot_err = self._ik.solve(
                self.data.qpos[self._arm_qpos],
                action[:3],
                xyzw_to_wxyz(quat_xyzw) / np.linalg.norm(quat_xyzw),
            )
            joint_action = np.r_[q, action[7]].astype(np.float32)
        # Both action spaces end here, in float32, so a joint-space replay of info["joint_action"]
        # applies bit-identical servo targets.
        joint_action = np.clip(joint_action, self._joint_low, self._joint_high)
        self.data.ctrl[:7] = joint_action[:7]
        self.data.ctrl[7:9] = float(joint_action[7]) * FINGER_STROKE
        mujoco.mj_step(self.model, self.data, nstep=self._n_substeps)
        self._steps += 1
        self._task.track(self.data)
        success = self._task.is_success(self.data)
        truncated = self._steps >= self._max_episode_steps and not success
        info = self._info(joint_action, pos_err, rot_err, success)
        if success or truncated:
            info["outcome"] = SUCCESS if success else self._task.failure(self.data)
            self._log_outcome(info["outcome"])
        return self._observation(), float(success), success, truncated, info

    def render(self) -> np.ndarray:
        """External view (240 x 320 x 3, uint8) for videos."""
        if self._external_renderer is None:
            self._external_renderer = mujoco.Renderer(self.model, *RENDER_SHAPE)
        self._external_renderer.update_scene(self.data, camera="external")
        return self._external_renderer.render()

    def close(self) -> None:
        for renderer in (*self._camera_renderers.values(), self._external_renderer):
            if renderer is not None:
                renderer.close()
        self._camera_renderers, self._external_renderer = {}, None

    @property
    def max_episode_steps(self) -> int:
        """Truncation limit in env steps (LeRobot's rollout reads the same value as ``_max_episode_steps``)."""
        return self._max_episode_steps

    # -- for scripted experts --------------------------------------------------------------------
    def privileged_state(self) -> dict[str, np.ndarray]:
        """Simulator-only object poses (robot base frame, quats x y z w); keys in docs/env.md."""
        return {k: np.asarray(v, dtype=np.float64) for k, v in self._task.privileged_state(self.data).items()}

    def ee_pose(self) -> np.ndarray:
        """TCP xyz + quat (x y z w, in the hemisphere of HOME_EE_QUAT), float64 (7,)."""
        site = self.data.site(TCP_SITE)
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, site.xmat)
        return np.r_[site.xpos, wxyz_to_xyzw(quat, HOME_EE_QUAT)]

    def gripper_state(self) -> float:
        """Mean finger closure in [0, 1] (0 open, 1 fully closed; ~0.56 on a 40 mm cube)."""
        return float(np.clip(self.data.qpos[self._finger_qpos].mean() / FINGER_STROKE, 0.0, 1.0))

    # -- internals -------------------------------------------------------------------------------
    def _validate(self, action: np.ndarray) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (8,):
            raise ValueError(
                f"action must have shape (8,) for action_space={self.action_space_name!r}, got {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action of shape (8,) contains NaN or inf: {a}")
        if self._ik is not None:
            norm = np.linalg.norm(a[3:7])
            if norm < 1e-6:
                raise ValueError(
                    "ee_pose action quaternion (x, y, z, w) at indices 3:7 has zero norm; give a unit quaternion"
                )
            a[3:7] /= norm  # normalise before clipping: unit-quaternion components are already in [-1, 1]
        return np.clip(a.astype(np.float32), self.action_space.low, self.action_space.high)

    def _log_outcome(self, outcome: str) -> None:
        if not self._logged_episode:
            return
        self._logged_episode = False  # one line per episode, even if stepped past its end
        record = {
            "seed": self._seed,
            "task": self.task,
            "outcome": outcome,
            "steps": self._steps,
            # Tells "carried it to the goal, never let go" from "still on the way" among timeouts.
            "held_over_goal": self._task.held_over_goal(self.data),
            "action_space": self.action_space_name,
            **self.conditions,
        }
        # One short line per write in append mode: the workers of an AsyncVectorEnv share the file.
        with self._outcome_log.open("a") as f:
            f.write(json.dumps(record) + "\n")

    def _apply_lighting(self) -> None:
        shadows = self.lighting == "shadows"
        # Index the arrays: assigning to the named accessor's attribute does not write through.
        self.model.light_active[self.model.light("main").id] = not shadows
        for i in range(3):
            self.model.light_active[self.model.light(f"shadow_{i}").id] = shadows
        if shadows:  # a dimmer headlight, so the three lights and their shadows dominate
            self.model.vis.headlight.ambient[:] = 0.15
            self.model.vis.headlight.diffuse[:] = 0.1
        elif self.lighting in LIGHT_VARIANTS:
            apply_light_variant(self.model, self.lighting)

    def _observation(self) -> dict[str, Any]:
        gripper = self.gripper_state()
        return {
            "pixels": {name: self._camera_image(name) for name in self.cameras},
            "agent_pos": np.r_[self.data.qpos[self._arm_qpos], gripper].astype(np.float32),
            "ee_pose": np.r_[self.ee_pose(), gripper].astype(np.float32),
        }

    def _camera_image(self, name: str) -> np.ndarray:
        """The observation camera ``name`` now, uint8 (*image_size, 3)."""
        renderer = self._camera_renderers.get(name)
        if renderer is None:
            renderer = self._camera_renderers[name] = mujoco.Renderer(self.model, *self.image_size)
        renderer.update_scene(self.data, camera=name)
        return renderer.render()

    def _info(
        self, joint_action: np.ndarray, pos_err: float, rot_err: float, success: bool
    ) -> dict[str, Any]:
        return {
            "is_success": bool(success),
            "joint_action": np.asarray(joint_action, dtype=np.float32),
            "ik_position_error": float(pos_err),
            "ik_rotation_error": float(rot_err),
        }
