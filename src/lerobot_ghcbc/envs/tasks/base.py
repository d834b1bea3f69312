"""What every task provides: randomisation at reset, a success test, failure tracking, privileged state."""

from __future__ import annotations

import abc
from typing import ClassVar

import mujoco
import numpy as np

from lerobot_ghcbc.quaternion import wxyz_to_xyzw

# Seven named colours (paper: block colours drawn from a set of seven), RGBA.
COLOURS: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.1, 0.1, 1.0),
    "green": (0.1, 0.7, 0.2, 1.0),
    "blue": (0.1, 0.25, 0.85, 1.0),
    "yellow": (0.95, 0.85, 0.1, 1.0),
    "cyan": (0.1, 0.8, 0.85, 1.0),
    "magenta": (0.8, 0.1, 0.75, 1.0),
    "orange": (0.95, 0.5, 0.05, 1.0),
}


class Task(abc.ABC):
    """One of the paper's tasks in the shared Sawyer scene.

    The robot base frame is the world frame (the base body sits at the origin, unrotated), so
    world poses from ``mujoco.MjData`` are already in the robot base frame.
    """

    name: ClassVar[str]
    xml: ClassVar[str]  # file in lerobot_ghcbc.sawyer_mjcf
    step_limit: ClassVar[int]  # default truncation, env steps at 20 Hz

    def __init__(self, model: mujoco.MjModel, unseen_colours: bool = False) -> None:
        self.model = model
        self.description = ""
        # Robustness option: draw the colours that carry no task information from
        # `perturbations.UNSEEN_COLOURS` (same palette size, so the same random numbers are drawn).
        self.unseen_colours = unseen_colours

    @abc.abstractmethod
    def reset(self, data: mujoco.MjData, rng: np.random.Generator) -> None:
        """Randomise object poses/colours in ``data`` (and colours in the model); set ``description``."""

    @abc.abstractmethod
    def is_success(self, data: mujoco.MjData) -> bool:
        """The paper's (RLBench's) success condition on the current state."""

    @abc.abstractmethod
    def track(self, data: mujoco.MjData) -> None:
        """After every control step: record the episode's events (grasps, releases, presses) for `failure`."""

    @abc.abstractmethod
    def failure(self, data: mujoco.MjData) -> str:
        """Why an unsuccessful episode that ends now failed: one of ``outcomes.FAILURE_CATEGORIES[name]``."""

    def held_over_goal(self, data: mujoco.MjData) -> bool | None:
        """Whether the hand holds the object over its goal now, where letting go would count as
        ``missed_*`` or succeed (recorded at a ``timeout``); None for tasks without a carry."""
        return None

    @abc.abstractmethod
    def privileged_state(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        """Poses an expert needs, robot base frame, quaternions (x, y, z, w)."""

    # Helpers shared by the tasks.
    def set_free_pose(self, data: mujoco.MjData, joint: str, pos: np.ndarray, quat_wxyz: np.ndarray) -> None:
        adr = self.model.joint(joint).qposadr[0]
        data.qpos[adr : adr + 3] = pos
        data.qpos[adr + 3 : adr + 7] = quat_wxyz
        data.qvel[self.model.joint(joint).dofadr[0] : self.model.joint(joint).dofadr[0] + 6] = 0.0

    def set_mocap_pose(self, data: mujoco.MjData, body: str, pos: np.ndarray, quat_wxyz: np.ndarray) -> None:
        mocap_id = self.model.body(body).mocapid[0]
        data.mocap_pos[mocap_id] = pos
        data.mocap_quat[mocap_id] = quat_wxyz

    @staticmethod
    def body_pose(data: mujoco.MjData, body: str) -> tuple[np.ndarray, np.ndarray]:
        """(pos, quat x y z w) of a body."""
        return data.body(body).xpos.copy(), wxyz_to_xyzw(data.body(body).xquat)
