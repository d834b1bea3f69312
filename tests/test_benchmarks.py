"""The sort box-visibility check's pinhole projection agrees with MuJoCo's own rendering."""

import importlib.util
from pathlib import Path

import numpy as np

from lerobot_ghcbc.constants import WRIST_CAMERA
from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

_PATH = Path(__file__).parents[1] / "benchmarks" / "target_visibility.py"
_spec = importlib.util.spec_from_file_location("target_visibility", _PATH)
visibility = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(visibility)


def _dominant(pixel: np.ndarray, channel: int) -> bool:
    others = np.delete(pixel, channel)
    return bool((pixel[channel] > others + 30).all())


def test_projected_box_and_block_land_on_their_colours():
    env = SawyerEnv(task="sort", action_space="joint")
    try:
        checked = 0
        for seed in range(4):
            obs, _ = env.reset(seed=seed)
            image = obs["pixels"][WRIST_CAMERA].astype(int)
            cam = env.model.camera(WRIST_CAMERA).id
            pos, mat = env.data.cam_xpos[cam], env.data.cam_xmat[cam].reshape(3, 3)
            fovy = float(env.model.cam_fovy[cam])
            state = env.privileged_state()
            # the blue box's floor and the red target block's top face
            points = np.stack(
                [state["target_box_pos"] + [0, 0, 0.006], state["target_block_pos"] + [0, 0, 0.02]]
            )
            pixels = visibility.project(points, pos, mat, fovy)
            for (col, row, _), seen, channel in zip(
                pixels, visibility.in_view(points, pos, mat, fovy), (2, 0), strict=True
            ):
                if seen:
                    checked += 1
                    pixel = image[int(row), int(col)]
                    assert _dominant(pixel, channel), (
                        f"seed {seed}: ({col:.0f}, {row:.0f}) is {pixel.tolist()}"
                    )
        assert checked >= 4
    finally:
        env.close()


def test_points_behind_or_beside_the_camera_are_out_of_view():
    pos, mat = np.zeros(3), np.eye(3)  # looking along -z
    points = np.array([[0, 0, -1.0], [0, 0, 1.0], [5.0, 0, -1.0], [0, 5.0, -1.0]])
    assert visibility.in_view(points, pos, mat, 75.0).tolist() == [True, False, False, False]
