"""Robustness options (issue 13): each changes the wrist image as specified, none changes the scene or the
physics, and at their defaults the world is the MJCF's, rendered bit for bit as before."""

from __future__ import annotations

from importlib.resources import files

import pytest

pytest.importorskip("mujoco")

import mujoco
import numpy as np

from lerobot_ghcbc.constants import WRIST_CAMERA
from lerobot_ghcbc.envs.perturbations import UNSEEN_COLOURS
from lerobot_ghcbc.envs.sawyer_env import TASK_CLASSES, SawyerEnv
from lerobot_ghcbc.envs.tasks.base import COLOURS
from lerobot_ghcbc.quaternion import quat_angle, wxyz_to_xyzw
from lerobot_ghcbc.world import MJCF_PACKAGE

PERTURBATIONS = {
    "brighter": {"lighting": "brighter"},
    "dimmer": {"lighting": "dimmer"},
    "side": {"lighting": "side"},
    "unseen": {"distractor_colours": "unseen"},
    "jitter": {"camera_jitter_mm": 10.0, "camera_jitter_deg": 4.0},
    "plain": {"table_texture": "plain"},
    "contrast": {"table_texture": "contrast"},
}
VISUAL_FIELDS = (
    "light_active",
    "light_diffuse",
    "light_dir",
    "mat_texid",
    "mat_rgba",
    "tex_data",
    "cam_pos",
    "cam_quat",
)


def _reset(task: str, seed: int = 0, **options) -> tuple[SawyerEnv, np.ndarray]:
    env = SawyerEnv(task=task, action_space="joint", **options)
    obs, _ = env.reset(seed=seed)
    return env, obs["pixels"][WRIST_CAMERA]


@pytest.mark.parametrize("task", list(TASK_CLASSES))
def test_defaults_leave_the_mjcf_world_untouched(task: str) -> None:
    env, image = _reset(task)
    pristine = mujoco.MjModel.from_xml_path(str(files(MJCF_PACKAGE) / TASK_CLASSES[task].xml))
    for name in VISUAL_FIELDS:
        np.testing.assert_array_equal(getattr(env.model, name), getattr(pristine, name), err_msg=name)
    for name in ("ambient", "diffuse"):
        np.testing.assert_array_equal(
            getattr(env.model.vis.headlight, name), getattr(pristine.vis.headlight, name)
        )
    # Render the env's state in the pristine model (with the colours the task drew): the same pixels.
    pristine.geom_rgba[:] = env.model.geom_rgba
    data = mujoco.MjData(pristine)
    data.qpos[:], data.mocap_pos[:], data.mocap_quat[:] = (
        env.data.qpos,
        env.data.mocap_pos,
        env.data.mocap_quat,
    )
    mujoco.mj_forward(pristine, data)
    with mujoco.Renderer(pristine, *image.shape[:2]) as renderer:
        renderer.update_scene(data, camera=WRIST_CAMERA)
        np.testing.assert_array_equal(renderer.render(), image)
    env.close()


@pytest.mark.parametrize("name", list(PERTURBATIONS))
def test_perturbation_changes_the_image_not_the_scene(name: str) -> None:
    default_env, default_image = _reset("sort", seed=3)
    env, image = _reset("sort", seed=3, **PERTURBATIONS[name])
    # Visibly changed (> 10 grey levels) on at least 1 % of the pixels, not a stray one.
    changed = np.abs(image.astype(int) - default_image.astype(int)).max(axis=-1) > 10
    assert changed.mean() > 0.01
    np.testing.assert_array_equal(env.data.qpos, default_env.data.qpos)
    np.testing.assert_array_equal(env.data.mocap_pos, default_env.data.mocap_pos)
    # ... and the same actions move the world the same way: the options are visual only.
    action = np.r_[env.data.qpos[:7] + 0.05, 1.0].astype(np.float32)
    for _ in range(3):
        env.step(action)
        default_env.step(action)
    np.testing.assert_array_equal(env.data.qpos, default_env.data.qpos)
    env.close()
    default_env.close()


def test_unseen_colours_replace_only_the_distractors() -> None:
    seen, _ = _reset("sort", seed=5)
    unseen, _ = _reset("sort", seed=5, distractor_colours="unseen")
    task = unseen._task
    rgba = {name: tuple(np.float32(c) for c in v) for name, v in UNSEEN_COLOURS.items()}
    for i in range(3):
        colour = tuple(unseen.model.geom(f"block_{i}").rgba)
        if i == task.target_block:
            assert colour == tuple(seen.model.geom(f"block_{i}").rgba) == tuple(np.float32(COLOURS["red"]))
        else:
            assert colour in rgba.values()
    other_box = unseen.model.geom(f"box_{1 - task.target_box}_floor").rgba
    assert tuple(other_box) in rgba.values()
    assert unseen.task_description == seen.task_description == "put the red block in the blue box"
    button, _ = _reset("push_button", seed=5, distractor_colours="unseen")
    assert tuple(button.model.geom("button_cap").rgba) in rgba.values()
    for env in (seen, unseen, button):
        env.close()


def test_unseen_colours_refused_where_there_are_none() -> None:
    with pytest.raises(ValueError, match="changes nothing in task 'basketball'"):
        SawyerEnv(task="basketball", distractor_colours="unseen")


def test_camera_jitter_has_the_size_asked_for_and_follows_the_seed() -> None:
    mm, deg = 12.0, 3.0
    env, _ = _reset("sort", seed=7, camera_jitter_mm=mm, camera_jitter_deg=deg)
    pristine = mujoco.MjModel.from_xml_path(str(files(MJCF_PACKAGE) / "sort.xml"))
    cam = pristine.camera(WRIST_CAMERA).id
    offset = env.model.cam_pos[cam] - pristine.cam_pos[cam]
    assert np.linalg.norm(offset) * 1000 == pytest.approx(mm)
    turn = quat_angle(wxyz_to_xyzw(env.model.cam_quat[cam]), wxyz_to_xyzw(pristine.cam_quat[cam]))
    assert np.rad2deg(turn) == pytest.approx(deg)
    first = env.model.cam_pos[cam].copy()
    env.reset(seed=8)
    assert not np.allclose(env.model.cam_pos[cam], first)  # a new offset per episode
    env.reset(seed=7)
    np.testing.assert_array_equal(env.model.cam_pos[cam], first)  # the same for the same seed
    env.close()


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"lighting": "disco"}, "lighting.*'disco'.*brighter, dimmer, side"),
        ({"table_texture": "wood"}, "table_texture.*'wood'.*plain, contrast"),
        ({"camera_jitter_mm": -1.0}, "camera_jitter_mm -1.0 must be >= 0"),
        ({"image_size": (120,)}, "image_size must be two integers >= 8"),
    ],
)
def test_bad_options_name_the_option(options: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        SawyerEnv(task="sort", **options)
