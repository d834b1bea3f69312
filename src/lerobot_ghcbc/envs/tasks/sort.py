"""Block sorting: pick the target block off the tray and place it into the target box (paper Table 1)."""

from __future__ import annotations

import mujoco
import numpy as np

from lerobot_ghcbc.envs.perturbations import UNSEEN_COLOURS
from lerobot_ghcbc.envs.tasks.base import COLOURS, Task
from lerobot_ghcbc.envs.tasks.contacts import LIFT_HEIGHT, Hand
from lerobot_ghcbc.quaternion import wxyz_to_xyzw, yaw_quat_wxyz

BLOCK_SIZE = 0.04  # m, cube edge
BLOCK_AREA_CENTRE = np.array([0.55, -0.08])  # m, also the tray centre
BLOCK_AREA = 0.25  # m, square side (paper: 250 x 250 mm)
MIN_BLOCK_GAP = 0.01  # m between block bounding circles (paper: >= 10 mm apart)
BOX_AREA_CENTRE = np.array([0.60, 0.28])
BOX_AREA = 0.35  # m, square side for box centres (paper: 350 x 350 mm)
# Paper: boxes 50 x 125 x 200 mm, read as height 50, width 125, length 200 (see sawyer_mjcf/README.md).
BOX_LENGTH, BOX_WIDTH, BOX_HEIGHT, BOX_WALL = 0.2, 0.125, 0.05, 0.005
TRAY_HALF = 0.145
_BOX_RADIUS = float(np.hypot(BOX_LENGTH, BOX_WIDTH) / 2)  # bounding circle, for non-collision
_BLOCK_RADIUS = float(BLOCK_SIZE / np.sqrt(2))
# The target is fixed by colour, as in the authors' sim (RLBench variation 0: the scene's target block
# and target box keep their colours; only poses and the distractors vary). Neither ACT nor GHCBC reads
# the task text, so with a random target the goal would be invisible to the policy.
TARGET_BLOCK_COLOUR = "red"
TARGET_BOX_COLOUR = "blue"
BLOCK_REST_Z = 0.004 + BLOCK_SIZE / 2  # m, block centre resting on the tray plate
# Failure analysis: a target let go within this margin (m) of the target box's footprint "missed the box".
MISS_MARGIN = 0.05
_RGBA = {**COLOURS, **UNSEEN_COLOURS}


def _colours(
    rng: np.random.Generator, target: str, n: int, target_index: int, unseen: bool = False
) -> list[str]:
    """n distinct colour names: ``target`` at ``target_index``, the others drawn from the six other seen
    colours, or from six unseen ones (same count, so the same random numbers are drawn)."""
    others = list(UNSEEN_COLOURS)[: len(COLOURS) - 1] if unseen else [c for c in COLOURS if c != target]
    names = [str(c) for c in rng.choice(others, size=n, replace=False)]
    names[target_index] = target
    return names


class SortTask(Task):
    name = "sort"
    xml = "sort.xml"
    step_limit = 170

    def reset(self, data: mujoco.MjData, rng: np.random.Generator) -> None:
        self.target_block = int(rng.integers(3))
        self.target_box = int(rng.integers(2))
        block_colours = _colours(rng, TARGET_BLOCK_COLOUR, 3, self.target_block, self.unseen_colours)
        box_colours = _colours(rng, TARGET_BOX_COLOUR, 2, self.target_box, self.unseen_colours)
        self.set_mocap_pose(data, "tray", np.r_[BLOCK_AREA_CENTRE, 0.0], yaw_quat_wxyz(0.0))

        blocks = self._sample_apart(
            rng, BLOCK_AREA_CENTRE, BLOCK_AREA - BLOCK_SIZE, 3, 2 * _BLOCK_RADIUS + MIN_BLOCK_GAP
        )
        for i, xy in enumerate(blocks):
            pos = np.r_[xy, BLOCK_REST_Z]
            self.set_free_pose(data, f"block_{i}", pos, yaw_quat_wxyz(rng.uniform(-np.pi, np.pi)))
            self.model.geom(f"block_{i}").rgba = _RGBA[block_colours[i]]

        boxes = self._sample_apart(rng, BOX_AREA_CENTRE, BOX_AREA, 2, 2 * _BOX_RADIUS + 0.01, avoid_tray=True)
        for i, xy in enumerate(boxes):
            self.set_mocap_pose(
                data, f"box_{i}", np.r_[xy, 0.0], yaw_quat_wxyz(rng.uniform(-np.pi / 2, np.pi / 2))
            )
            rgba = _RGBA[box_colours[i]]
            for part in ("floor", "wall_px", "wall_nx", "wall_py", "wall_ny"):
                self.model.geom(f"box_{i}_{part}").rgba = rgba
        self.block_colour, self.box_colour = TARGET_BLOCK_COLOUR, TARGET_BOX_COLOUR
        self.description = f"put the {self.block_colour} block in the {self.box_colour} box"
        self._hand = Hand(self.model)
        self._lifted = np.zeros(3, dtype=bool)  # per block: ever held between the fingers and lifted
        self._holding_target = False
        self._released_over_box = False  # where the target was last let go

    @staticmethod
    def _sample_apart(
        rng: np.random.Generator,
        centre: np.ndarray,
        side: float,
        n: int,
        min_dist: float,
        avoid_tray: bool = False,
    ) -> np.ndarray:
        """n centres uniform in a square, pairwise >= min_dist apart (bounding circles, so any yaw is
        collision-free); the whole set is redrawn on failure so the loop cannot get stuck."""
        while True:
            xy = centre + rng.uniform(-0.5, 0.5, (n, 2)) * side
            dists = np.linalg.norm(xy[:, None] - xy[None], axis=-1)[np.triu_indices(n, 1)]
            clear = np.linalg.norm(np.maximum(np.abs(xy - BLOCK_AREA_CENTRE) - TRAY_HALF, 0.0), axis=1)
            if np.all(dists >= min_dist) and (not avoid_tray or np.all(clear >= min_dist / 2)):
                return xy

    def block_in_box(self, data: mujoco.MjData, block: int, box: int) -> bool:
        """Block centre inside the box's inner volume, below the rim."""
        box_body = data.body(f"box_{box}")
        local = box_body.xmat.reshape(3, 3).T @ (data.body(f"block_{block}").xpos - box_body.xpos)
        return bool(
            abs(local[0]) < BOX_LENGTH / 2 - BOX_WALL
            and abs(local[1]) < BOX_WIDTH / 2 - BOX_WALL
            and 0.0 < local[2] < BOX_HEIGHT
        )

    def is_success(self, data: mujoco.MjData) -> bool:
        return self.block_in_box(data, self.target_block, self.target_box)

    def track(self, data: mujoco.MjData) -> None:
        for i in range(3):
            held = self._hand.holds(data, f"block_{i}")
            self._lifted[i] |= held and data.body(f"block_{i}").xpos[2] > BLOCK_REST_Z + LIFT_HEIGHT
            if i == self.target_block:
                if self._holding_target and not held:
                    self._released_over_box = self._over_target_box(data)
                self._holding_target = held and bool(self._lifted[i])

    def failure(self, data: mujoco.MjData) -> str:
        target = self.target_block
        if self.block_in_box(data, target, 1 - self.target_box):
            return "wrong_box"
        if self._hand.holds(data, f"block_{target}"):
            return "timeout"
        if self._lifted[target]:
            return "missed_box" if self._released_over_box else "dropped"
        if self._lifted.any():
            return "grasped_distractor"
        return "no_grasp"

    def held_over_goal(self, data: mujoco.MjData) -> bool:
        return self._hand.holds(data, f"block_{self.target_block}") and self._over_target_box(data)

    def _over_target_box(self, data: mujoco.MjData) -> bool:
        """The target block above the target box's footprint grown by MISS_MARGIN (box frame, xy)."""
        box = data.body(f"box_{self.target_box}")
        local = box.xmat.reshape(3, 3).T @ (data.body(f"block_{self.target_block}").xpos - box.xpos)
        return bool(
            abs(local[0]) < BOX_LENGTH / 2 + MISS_MARGIN and abs(local[1]) < BOX_WIDTH / 2 + MISS_MARGIN
        )

    def goal_opening(self, data: mujoco.MjData) -> np.ndarray:
        """(5, 3), world frame: the target box's rim centre, then its four rim corners."""
        box = data.body(f"box_{self.target_box}")
        corners = np.array([[0, 0], [1, 1], [1, -1], [-1, 1], [-1, -1]]) * [BOX_LENGTH / 2, BOX_WIDTH / 2]
        return box.xpos + np.c_[corners, np.full(5, BOX_HEIGHT)] @ box.xmat.reshape(3, 3).T

    def privileged_state(self, data: mujoco.MjData) -> dict[str, np.ndarray]:
        block = data.body(f"block_{self.target_block}")
        box = data.body(f"box_{self.target_box}")
        return {
            "target_block_pos": block.xpos.copy(),
            "target_block_quat": wxyz_to_xyzw(block.xquat),
            "target_block_size": np.full(3, BLOCK_SIZE),
            "target_box_pos": box.xpos.copy(),  # centre of the box's footprint on the table
            "target_box_quat": wxyz_to_xyzw(box.xquat),
            # inner opening (length along box x, width along box y) and wall height
            "target_box_opening": np.array([BOX_LENGTH - 2 * BOX_WALL, BOX_WIDTH - 2 * BOX_WALL]),
            "target_box_height": np.array([BOX_HEIGHT]),
            "goal_opening": self.goal_opening(data),
            "block_positions": np.stack([data.body(f"block_{i}").xpos.copy() for i in range(3)]),
            "target_block_index": np.array([self.target_block]),
        }
