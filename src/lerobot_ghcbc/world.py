"""The Sawyer world's facts, each stated once: tasks, action spaces, joints, vector layouts, home pose.

Every layer (env, env config, experts, recorder, dataset features) takes these names from here and
checks a user's choice with :func:`check_choice`, so a wrong ``--task`` reads the same everywhere.
Nothing here needs MuJoCo: the home pose is read from the ``home`` keyframe of
``envs/sawyer_mjcf/sawyer.xml`` as plain XML, so the policy side can use the module without the
``sim`` extra.

Vector layouts (all 8 channels, the gripper last, at :data:`GRIPPER_INDEX`):

- state ``agent_pos`` / ``observation.state``: the 7 arm joint angles (rad) + gripper closure
  in [0, 1] (0 open, 1 closed), :data:`STATE_NAMES`;
- EE pose ``ee_pose`` / ``observation.ee_pose``: TCP position (m, robot base frame) + quaternion
  (x, y, z, w) + gripper closure, :data:`EE_POSE_NAMES`;
- action: ``joint`` (7 joint targets, rad) or ``ee_pose`` (TCP position + quaternion), then the
  gripper command in [0, 1], :data:`ACTION_NAMES`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Collection
from importlib.resources import files
from typing import Any

import numpy as np

TASKS = ("sort", "push_button", "basketball")
ACTION_SPACES = ("ee_pose", "joint")
# One light without shadows (fast), the paper's three with shadows, and the robustness variants of the
# default light (`envs/perturbations.py`): brighter, dimmer, from the side.
LIGHTINGS = ("default", "shadows", "brighter", "dimmer", "side")
# The paper's wrist image, (height, width) of RGB frames: the default of the env, the env config, the
# recorder and the dataset features, each of which takes another size (`--env.image_height/width`).
WRIST_IMAGE_SIZE = (120, 160)
# The env's observation cameras (MJCF camera names; `pixels.<name>` -> `observation.images.<name>`):
# the wrist camera (the paper's only one) and the fixed external view of the contact sheet, rendered
# at the same size. `wrist` alone is the default everywhere.
CAMERAS = ("wrist", "external")
DEFAULT_CAMERAS = ("wrist",)

ARM_JOINTS = tuple(f"right_j{i}" for i in range(7))
FINGER_JOINTS = ("left_finger", "right_finger")

STATE_NAMES = (*ARM_JOINTS, "gripper")
EE_POSE_NAMES = ("x", "y", "z", "qx", "qy", "qz", "qw", "gripper")
ACTION_NAMES: dict[str, tuple[str, ...]] = {
    "ee_pose": (*EE_POSE_NAMES[:7], "gripper_cmd"),
    "joint": (*ARM_JOINTS, "gripper_cmd"),
}
STATE_DIM = len(STATE_NAMES)
EE_POSE_DIM = len(EE_POSE_NAMES)
ACTION_DIM = len(ACTION_NAMES["ee_pose"])
GRIPPER_INDEX = 7  # the gripper channel of the state, the EE pose and both action spaces

MJCF_PACKAGE = "lerobot_ghcbc.sawyer_mjcf"  # envs/sawyer_mjcf/, shipped as package data
ROBOT_XML = "sawyer.xml"
HOME_KEYFRAME = "home"


def check_choice(arg_name: str, value: Any, allowed: Collection[Any]) -> Any:
    """Return ``value`` if it is one of ``allowed``, else raise ``ValueError`` naming the valid choices.

    The one message format of every layer, e.g. ``--task 'stack' is unknown; choose one of sort,
    push_button, basketball``. ``arg_name`` is the name as the user wrote it: a flag (``--task``), a
    config field (``env.task``) or a keyword argument (``task``).
    """
    if value not in allowed:
        choices = ", ".join(str(choice) for choice in allowed)
        raise ValueError(f"{arg_name} {value!r} is unknown; choose one of {choices}")
    return value


def parse_cameras(arg_name: str, value: str | Collection[str]) -> tuple[str, ...]:
    """``"wrist,external"`` (or a sequence of names) -> ``("wrist", "external")``, each one of
    ``CAMERAS``, at least one, none twice; else ``ValueError`` naming ``arg_name``."""
    names = [name.strip() for name in value.split(",")] if isinstance(value, str) else list(value)
    if not names or "" in names or len(set(names)) != len(names):
        raise ValueError(
            f"{arg_name} {value!r} must list cameras once each, comma-separated, from {', '.join(CAMERAS)}"
        )
    for name in names:
        check_choice(arg_name, name, CAMERAS)
    return tuple(names)


def action_space_of(action_names: list[str] | tuple[str, ...] | None) -> str | None:
    """The action space whose channel names are ``action_names`` (a dataset's ``action`` names), or None."""
    if action_names is None:
        return None
    for space, names in ACTION_NAMES.items():
        if tuple(action_names) == tuple(names):
            return space
    return None


def keyframe_qpos(name: str, xml: str = ROBOT_XML) -> np.ndarray:
    """``qpos`` of the keyframe ``name`` in ``envs/sawyer_mjcf/<xml>``, float64, read as XML (no MuJoCo)."""
    root = ET.fromstring((files(MJCF_PACKAGE) / xml).read_text())
    for key in root.iter("key"):
        if key.get("name") == name:
            return np.array(key.get("qpos", "").split(), dtype=np.float64)
    raise ValueError(f"keyframe {name!r} not found in {xml}")


# The paper's initial posture (0, -60, 0, 60, 0, 90, 0) deg, as written in the MJCF `home` keyframe
# (whose qpos starts with the arm joints, in ARM_JOINTS order). Read-only: it is shared.
HOME_Q = keyframe_qpos(HOME_KEYFRAME)[: len(ARM_JOINTS)]
HOME_Q.flags.writeable = False

__all__ = [
    "ACTION_DIM",
    "ACTION_NAMES",
    "ACTION_SPACES",
    "ARM_JOINTS",
    "CAMERAS",
    "DEFAULT_CAMERAS",
    "EE_POSE_DIM",
    "EE_POSE_NAMES",
    "FINGER_JOINTS",
    "GRIPPER_INDEX",
    "HOME_KEYFRAME",
    "HOME_Q",
    "LIGHTINGS",
    "MJCF_PACKAGE",
    "ROBOT_XML",
    "STATE_DIM",
    "STATE_NAMES",
    "TASKS",
    "WRIST_IMAGE_SIZE",
    "action_space_of",
    "check_choice",
    "keyframe_qpos",
    "parse_cameras",
]
