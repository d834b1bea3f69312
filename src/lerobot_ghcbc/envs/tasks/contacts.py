"""Contact queries on the simulator's state, for the tasks' failure tracking (who touches, who holds)."""

from __future__ import annotations

import mujoco
import numpy as np

FINGER_BODIES = ("left_finger", "right_finger")
# Everything of the robot that can press or push an object: the last link, the palm and the fingers.
HAND_BODIES = ("right_l6", "hand", *FINGER_BODIES)
LIFT_HEIGHT = 0.01  # m above its resting height: an object held this high counts as lifted


def touching(model: mujoco.MjModel, data: mujoco.MjData, body: int) -> set[int]:
    """Ids of the bodies in contact with body ``body`` now."""
    n = data.ncon
    if n == 0:
        return set()
    bodies = model.geom_bodyid[np.asarray(data.contact.geom[:n])]  # (n, 2)
    return {int(b) for b in bodies[bodies[:, 0] == body, 1]} | {
        int(b) for b in bodies[bodies[:, 1] == body, 0]
    }


class Hand:
    """Body ids of the gripper, resolved once per model."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.fingers = {model.body(name).id for name in FINGER_BODIES}
        self.parts = {model.body(name).id for name in HAND_BODIES}

    def holds(self, data: mujoco.MjData, body: str) -> bool:
        """Both fingers touch ``body``: it is pinched between them."""
        return self.fingers <= touching(self.model, data, self.model.body(body).id)

    def touches(self, data: mujoco.MjData, body: str) -> bool:
        """Some part of the hand touches ``body``."""
        return bool(self.parts & touching(self.model, data, self.model.body(body).id))
