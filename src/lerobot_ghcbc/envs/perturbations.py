"""The robustness suite's changes to the Sawyer world: lighting, unseen colours, camera jitter, table texture.

Each is an env option that is off by default (``--env.lighting``, ``--env.distractor_colours``,
``--env.camera_jitter_mm`` / ``--env.camera_jitter_deg``, ``--env.table_texture``); at its default the
option does not touch the model, so default renders stay bit-identical. All of them change only what
the wrist camera sees, never the physics or the scene layout: under the same seed every condition
places the same objects at the same poses (the colour palettes have the sizes of the seen ones, so
the task draws the same random numbers, and camera jitter draws from its own generator).

Plain numpy on ``mujoco.MjModel`` arrays; nothing here imports MuJoCo.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from lerobot_ghcbc.quaternion import axis_angle_quat, quat_multiply, wxyz_to_xyzw, xyzw_to_wxyz
from lerobot_ghcbc.world import check_choice

DISTRACTOR_COLOURS = ("seen", "unseen")
TABLE_TEXTURES = ("default", "plain", "contrast")

# Colours no demo shows, for the objects whose colour carries no task information (sort: the two
# distractor blocks and the other box; push_button: the single button). None is close to the sort
# targets (red block, blue box) or the white tray. Seven, as many as the seen palette (tasks/base.py COLOURS).
UNSEEN_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "lime": (0.6, 0.95, 0.2, 1.0),
    "black": (0.06, 0.06, 0.06, 1.0),
    "brown": (0.45, 0.27, 0.1, 1.0),
    "pink": (0.98, 0.6, 0.78, 1.0),
    "grey": (0.5, 0.5, 0.5, 1.0),
    "olive": (0.45, 0.45, 0.08, 1.0),
    "lavender": (0.7, 0.62, 0.95, 1.0),
}

# Lighting variants of the default scene (one directional light "main" + the headlight), by factor on
# the MJCF values: `diffuse` scales the main light, `headlight` the headlight's ambient and diffuse.
# "side": the main light comes in at 45 deg from the robot's left instead of straight down.
LIGHT_VARIANTS: dict[str, dict[str, Any]] = {
    "brighter": {"diffuse": 1.8, "headlight": 1.5},
    "dimmer": {"diffuse": 0.4, "headlight": 0.45},
    "side": {"diffuse": 1.4, "headlight": 0.5, "dir": (0.0, -0.7071, -0.7071)},
}


def apply_light_variant(model: Any, variant: str) -> None:
    """Scale / turn the default scene's lights in place (``variant`` a key of ``LIGHT_VARIANTS``)."""
    spec = LIGHT_VARIANTS[variant]
    main = model.light("main").id
    # Index the arrays: assigning to the named accessor's attribute does not write through.
    model.light_diffuse[main] = model.light_diffuse[main] * spec["diffuse"]
    model.vis.headlight.ambient[:] = np.asarray(model.vis.headlight.ambient) * spec["headlight"]
    model.vis.headlight.diffuse[:] = np.asarray(model.vis.headlight.diffuse) * spec["headlight"]
    if "dir" in spec:
        model.light_dir[main] = spec["dir"]


def apply_table_texture(model: Any, texture: str) -> None:
    """Change the table's look in place: ``plain`` (untextured blue-grey) or ``contrast`` (a coarse
    black-and-white checker instead of the default low-contrast brown one). Call before any renderer
    is created: textures are uploaded to the GL context when the renderer is built."""
    if texture == "default":
        return
    material = model.material("table").id
    if texture == "plain":
        model.mat_texid[material] = -1
        model.mat_rgba[material] = (0.42, 0.48, 0.55, 1.0)
        return
    tex = model.texture("grid").id
    h, w, c = int(model.tex_height[tex]), int(model.tex_width[tex]), int(model.tex_nchannel[tex])
    rows, cols = np.indices((h, w))
    light = ((rows // (h // 2)) + (cols // (w // 2))) % 2 == 0  # 2 x 2 squares per texture repeat
    pixels = np.where(light[..., None], 235, 25).astype(np.uint8).repeat(c, axis=-1)
    adr = int(model.tex_adr[tex])
    model.tex_data[adr : adr + h * w * c] = pixels.reshape(-1)


# Tasks whose scene has objects with task-irrelevant random colours (`distractor_colours="unseen"`).
COLOURED_TASKS = ("sort", "push_button")


def check_world_options(
    task: str,
    distractor_colours: str = "seen",
    camera_jitter_mm: float = 0.0,
    camera_jitter_deg: float = 0.0,
    table_texture: str = "default",
    prefix: str = "",
) -> None:
    """``ValueError`` for a robustness option that is unknown or would silently change nothing.

    The one check of the env and its LeRobot config; ``prefix`` (``"env."``) names the fields as typed.
    """
    check_choice(f"{prefix}distractor_colours", distractor_colours, DISTRACTOR_COLOURS)
    check_choice(f"{prefix}table_texture", table_texture, TABLE_TEXTURES)
    if distractor_colours == "unseen" and task not in COLOURED_TASKS:
        raise ValueError(
            f"{prefix}distractor_colours='unseen' changes nothing in task {task!r}: its scene has no "
            f"random colours (tasks with them: {', '.join(COLOURED_TASKS)})"
        )
    for name, value in (("camera_jitter_mm", camera_jitter_mm), ("camera_jitter_deg", camera_jitter_deg)):
        if not value >= 0:
            raise ValueError(f"{prefix}{name} {value!r} must be >= 0 (0 = no jitter)")


def check_image_size(size: Any, prefix: str = "image_size") -> tuple[int, int]:
    """``size`` as a (height, width) tuple of ints >= 8, else ``ValueError`` naming ``prefix``."""
    try:
        height, width = (int(v) for v in size)
        valid = (height, width) == tuple(size) and min(height, width) >= 8
    except (TypeError, ValueError):
        valid = False
    if not valid:
        raise ValueError(f"{prefix} must be two integers >= 8 (height, width), got {size!r}")
    return height, width


class CameraJitter:
    """A per-episode offset of the wrist camera's mount: a translation of exactly ``mm`` millimetres
    and a rotation of exactly ``deg`` degrees, each about a uniformly random direction (a
    calibration error of known size, not noise that averages out within an episode).

    Draws from its own generator, re-seeded from the episode seed, so the task's randomisation (and
    so the scene) under a seed is the same with and without jitter.
    """

    SEED_SALT = 0x6A17  # separates this stream from the env's np_random for the same seed

    def __init__(self, model: Any, camera: str, mm: float, deg: float) -> None:
        self.model = model
        self.camera = model.camera(camera).id
        self.mm, self.deg = float(mm), float(deg)
        self.pos0 = model.cam_pos[self.camera].copy()
        self.quat0 = model.cam_quat[self.camera].copy()  # (w, x, y, z), relative to the hand
        self.rng = np.random.default_rng()

    @property
    def active(self) -> bool:
        return self.mm > 0 or self.deg > 0

    def reset(self, seed: int | None) -> None:
        """Draw this episode's offset (re-seeding first when the episode has a seed)."""
        if not self.active:
            return
        if seed is not None:
            self.rng = np.random.default_rng([seed, self.SEED_SALT])
        shift, axis = self.rng.normal(size=(2, 3))
        self.model.cam_pos[self.camera] = self.pos0 + shift / np.linalg.norm(shift) * self.mm / 1000.0
        turn = axis_angle_quat(axis / np.linalg.norm(axis), np.deg2rad(self.deg))
        quat = quat_multiply(wxyz_to_xyzw(self.quat0), turn)  # turn in the camera's own frame
        self.model.cam_quat[self.camera] = xyzw_to_wxyz(quat / np.linalg.norm(quat))


__all__ = [
    "COLOURED_TASKS",
    "DISTRACTOR_COLOURS",
    "LIGHT_VARIANTS",
    "TABLE_TEXTURES",
    "UNSEEN_COLOURS",
    "CameraJitter",
    "apply_light_variant",
    "apply_table_texture",
    "check_image_size",
    "check_world_options",
]
