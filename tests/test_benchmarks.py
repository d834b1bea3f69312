"""Benchmark helpers: the sort box-visibility projection agrees with MuJoCo's rendering; the
action-lead check finds demo rests and still video stretches."""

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


_LEAD_PATH = Path(__file__).parents[1] / "benchmarks" / "action_lead.py"
_lead_spec = importlib.util.spec_from_file_location("action_lead", _LEAD_PATH)
action_lead = importlib.util.module_from_spec(_lead_spec)
_lead_spec.loader.exec_module(action_lead)


def test_rest_runs_skip_turnarounds_shorter_than_min_run():
    lead = np.array([0.2, 2.0, 6.0, 60.0, 6.0, 1.0, 1.0, 1.0, 1.0, 5.0, 0.0, 0.0])
    assert action_lead.rest_runs(lead, rest_mm=3.0, min_run=3) == [(5, 9)]
    assert action_lead.rest_runs(lead, rest_mm=3.0, min_run=2) == [(0, 2), (5, 9), (10, 12)]


def test_motion_finds_the_still_start_and_when_the_scene_moves():
    frames = np.zeros((40, 8, 8), dtype=np.uint8)
    frames[20:] = (np.arange(20, 40) * 5)[:, None, None]  # still for 20 frames, then changing
    moving_later = action_lead.motion(frames, stride=5, still=0.05)
    assert moving_later["longest_still_from"] == 0
    assert moving_later["longest_still_steps"] == 20
    assert moving_later["still_share"] == round(15 / 35, 3)
    assert not moving_later["never_leaves_start"]
    stalled = action_lead.motion(np.zeros((40, 8, 8), dtype=np.uint8), stride=5, still=0.05)
    assert stalled["never_leaves_start"] and stalled["still_share"] == 1.0
    too_short = action_lead.motion(np.zeros((5, 8, 8), dtype=np.uint8), stride=5, still=0.05)
    assert too_short["still_share"] is None and not too_short["never_leaves_start"]
