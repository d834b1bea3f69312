"""Button pushing: press a randomly placed button; success when its cap travels > 3 mm (RLBench)."""

from __future__ import annotations

import mujoco
import numpy as np

from lerobot_ghcbc.envs.perturbations import UNSEEN_COLOURS
from lerobot_ghcbc.envs.tasks.base import COLOURS, Task
from lerobot_ghcbc.envs.tasks.contacts import Hand
from lerobot_ghcbc.quaternion import wxyz_to_xyzw, yaw_quat_wxyz

AREA_CENTRE = np.array([0.62, 0.12])
AREA = 0.25  # m, square side for the button's position
SUCCESS_DEPTH = 0.003  # m (RLBench: button joint moves > 3 mm)
CAP_RADIUS = 0.025
# m of cap travel that shows the cap was pressed at all (failure analysis); its own weight sags it ~0.7 mm.
MOVED_DEPTH = 0.0015


class PushButtonTask(Task):
    name = "push_button"
    xml = "push_button.xml"
    step_limit = 55

    def reset(self, data: mujoco.MjData, rng: np.random.Generator) -> None:
        xy = AREA_CENTRE + rng.uniform(-0.5, 0.5, 2) * AREA
        self.set_mocap_pose(data, "button_base", np.r_[xy, 0.0], yaw_quat_wxyz(rng.uniform(-np.pi, np.pi)))
        # The only button: its colour carries no task information, so it is the "distractor" colour.
        palette = UNSEEN_COLOURS if self.unseen_colours else COLOURS  # both of 7: the same draw
        colour = list(palette)[int(rng.integers(len(palette)))]
        self.model.geom("button_cap").rgba = palette[colour]
        self.description = f"push the {colour} button"
        self._hand = Hand(self.model)
        self._touched_cap = self._touched_housing = False
        self._max_depth = 0.0

    def press_depth(self, data: mujoco.MjData) -> float:
        return float(data.joint("button").qpos[0])

    def is_success(self, data: mujoco.MjData) -> bool:
        return self.press_depth(data) > SUCCESS_DEPTH

    def track(self, data: mujoco.MjData) -> None:
        self._touched_cap |= self._hand.touches(data, "button_cap")
        self._touched_housing |= self._hand.touches(data, "button_base")
        self._max_depth = max(self._max_depth, self.press_depth(data))

    def failure(self, data: mujoco.MjData) -> str:
        # No distractor buttons in this scene (RLBench's push_button has one button), so no
        # "pressed a distractor" category.
        if self._hand.touches(data, "button_cap"):
            return "timeout"
        if self._touched_cap or self._max_depth > MOVED_DEPTH:
            return "weak_press"
        if self._touched_housing:
            return "missed_cap"
        return "no_press"

    def privileged_state(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        cap = data.body("button_cap")
        top = cap.xpos + cap.xmat.reshape(3, 3)[:, 2] * 0.02  # centre of the cap's top face
        return {
            "button_pos": top,
            "button_quat": wxyz_to_xyzw(data.body("button_base").xquat),
            "button_radius": np.array([CAP_RADIUS]),
            "press_depth": np.array([self.press_depth(data)]),
            "success_depth": np.array([SUCCESS_DEPTH]),
        }
