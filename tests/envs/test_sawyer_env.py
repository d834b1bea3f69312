"""SawyerEnv behaviour: spaces, determinism, IK tracking, grasping, joint replay, bad inputs."""

import pytest

pytest.importorskip("mujoco")

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

from lerobot_ghcbc.constants import ACTION_SPACES, GYM_NAMESPACE, TASKS
from lerobot_ghcbc.envs.sawyer_env import HOME_EE_QUAT, HOME_Q, SawyerEnv
from lerobot_ghcbc.experts.base import hand_yaw, nearest_equivalent_yaw, top_down_quat
from lerobot_ghcbc.quaternion import quat_angle, quat_yaw


@pytest.fixture
def make():
    envs: list[SawyerEnv] = []

    def _make(**kwargs) -> SawyerEnv:
        envs.append(SawyerEnv(**kwargs))
        return envs[-1]

    yield _make
    for env in envs:
        env.close()


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("action_space", ACTION_SPACES)
def test_check_env(task: str, action_space: str) -> None:
    env = gym.make(f"{GYM_NAMESPACE}/{task}-v0", action_space=action_space, disable_env_checker=True)
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert obs["pixels"]["wrist"].shape == (120, 160, 3) and obs["pixels"]["wrist"].dtype == np.uint8
    assert obs["agent_pos"].shape == obs["ee_pose"].shape == (8,)
    assert info["joint_action"].dtype == np.float32 and info["is_success"] is False
    assert env.unwrapped.render().shape == (240, 320, 3)
    assert env.unwrapped.task_description and env.metadata["render_fps"] == 20
    env.close()


def test_initial_posture_and_view(make) -> None:
    env = make(task="sort", action_space="joint")
    obs, _ = env.reset(seed=1)
    np.testing.assert_allclose(obs["agent_pos"][:7], HOME_Q, atol=1e-6)
    assert np.dot(obs["ee_pose"][3:7], HOME_EE_QUAT) > 0.999  # signed into the home hemisphere
    # The tray (light grey) and the boxes are in the wrist view: not a uniform table image.
    img = obs["pixels"]["wrist"].astype(float)
    assert (img.min(axis=2) > 170).mean() > 0.02  # tray pixels


def test_reset_is_deterministic(make) -> None:
    a, b = make(task="sort"), make(task="sort")
    obs_a, _ = a.reset(seed=7)
    obs_b, _ = b.reset(seed=7)
    np.testing.assert_array_equal(a.data.qpos, b.data.qpos)
    np.testing.assert_array_equal(obs_a["pixels"]["wrist"], obs_b["pixels"]["wrist"])
    assert a.task_description == b.task_description
    b.reset(seed=8)
    assert not np.array_equal(a.data.qpos, b.data.qpos)
    action = np.r_[obs_a["ee_pose"][:3] + np.array([0.05, 0, -0.05]), obs_a["ee_pose"][3:7], 1.0].astype(
        np.float32
    )
    b.reset(seed=7)
    for _ in range(5):
        obs_a = a.step(action)[0]
        obs_b = b.step(action)[0]
    np.testing.assert_array_equal(a.data.qpos, b.data.qpos)
    np.testing.assert_array_equal(obs_a["pixels"]["wrist"], obs_b["pixels"]["wrist"])


@pytest.mark.parametrize(
    ("offset", "yaw_deg"),
    [((0.0, 0.0, -0.3), 100.0), ((-0.15, -0.25, -0.2), 60.0), ((0.1, 0.2, -0.25), 150.0)],
)
def test_ik_tracks_reachable_targets(make, offset, yaw_deg) -> None:
    env = make(task="push_button")
    obs, _ = env.reset(seed=0)
    target_pos, target_quat = obs["ee_pose"][:3] + np.array(offset), top_down_quat(np.deg2rad(yaw_deg))
    for _ in range(25):  # the servos settle within ~1 s
        _, _, _, _, info = env.step(np.r_[target_pos, target_quat, 0.0].astype(np.float32))
    pose = env.ee_pose()
    assert np.linalg.norm(pose[:3] - target_pos) < 0.005
    assert np.rad2deg(quat_angle(pose[3:], target_quat)) < 3.0
    assert info["ik_position_error"] < 1e-3 and info["ik_rotation_error"] < np.deg2rad(1)


def test_ik_reports_unreachable_residual(make) -> None:
    env = make(task="push_button")
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.r_[1.1, 0.0, 0.9, top_down_quat(0.0), 0.0].astype(np.float32))
    assert info["ik_position_error"] > 0.05
    # The best effort the IK returns still respects the joint limits (those of the observed state).
    limits = env.observation_space["agent_pos"]
    assert np.all(info["joint_action"] >= limits.low) and np.all(info["joint_action"] <= limits.high)


def _scripted_grasp_lift(env: SawyerEnv, seed: int) -> tuple[list[np.ndarray], np.ndarray]:
    env.reset(seed=seed)
    state = env.privileged_state()
    # Fingers across the cube faces nearest the hand's yaw (a cube repeats every 90 degrees).
    yaw = nearest_equivalent_yaw(quat_yaw(state["target_block_quat"]), hand_yaw(env.ee_pose()[3:]), np.pi / 2)
    block, quat = state["target_block_pos"], top_down_quat(yaw)
    joint_actions: list[np.ndarray] = []
    for pos, grip, steps in (
        (block + np.array([0, 0, 0.12]), 0, 20),
        (block, 0, 15),
        (block, 1, 10),
        (block + np.array([0, 0, 0.2]), 1, 20),
    ):
        start = env.ee_pose()[:3]
        for s in range(1, steps + 1):
            info = env.step(np.r_[start + (pos - start) * s / steps, quat, grip].astype(np.float32))[4]
            joint_actions.append(info["joint_action"])
    return joint_actions, env.privileged_state()["target_block_pos"]


@pytest.mark.parametrize("seed", [0, 3])
def test_grasp_lift_and_joint_replay(make, seed: int) -> None:
    ee_env = make(task="sort", action_space="ee_pose")
    joint_actions, lifted = _scripted_grasp_lift(ee_env, seed)
    assert lifted[2] > 0.15, "block was not lifted with the gripper"
    assert 0.3 < ee_env.gripper_state() < 0.8  # closed on the 40 mm cube, not empty
    # Replaying info["joint_action"] in joint space reproduces the trajectory bit for bit.
    joint_env = make(task="sort", action_space="joint")
    joint_env.reset(seed=seed)
    for a in joint_actions:
        joint_env.step(a)
    np.testing.assert_array_equal(joint_env.data.qpos, ee_env.data.qpos)


def test_bad_actions_raise(make) -> None:
    env = make(task="sort", action_space="ee_pose")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"\(8,\)"):
        env.step(np.zeros(7, np.float32))
    for bad in (np.nan, np.inf):
        a = np.r_[0.6, 0, 0.3, 0, 1, 0, 0, 0].astype(np.float32)
        a[0] = bad
        with pytest.raises(ValueError, match=r"\(8,\)"):
            env.step(a)
    with pytest.raises(ValueError, match="zero norm"):
        env.step(np.r_[0.6, 0, 0.3, 0, 0, 0, 0, 0].astype(np.float32))


def test_unknown_choices_list_valid_ones() -> None:
    with pytest.raises(ValueError, match="sort"):
        SawyerEnv(task="stack")
    with pytest.raises(ValueError, match="ee_pose"):
        SawyerEnv(action_space="cartesian")
    with pytest.raises(ValueError, match="shadows"):
        SawyerEnv(lighting="dark")


def test_out_of_range_actions_are_clipped(make) -> None:
    env = make(task="sort", action_space="joint")
    env.reset(seed=0)
    info = env.step(np.r_[np.full(7, 10.0), 5.0].astype(np.float32))[4]
    np.testing.assert_array_equal(info["joint_action"], env.action_space.high)
    env_ee = make(task="sort", action_space="ee_pose")
    env_ee.reset(seed=0)
    info = env_ee.step(np.r_[0.6, 0.1, 0.3, 0, 2, 0, 0, -3].astype(np.float32))[
        4
    ]  # quat normalised, grip -> 0
    assert info["joint_action"][7] == 0.0 and info["ik_position_error"] < 1e-3


def test_ee_action_accepts_either_quaternion_sign(make) -> None:
    """q and -q are the same rotation: both give the same joint targets."""
    joints = []
    for sign in (1.0, -1.0):
        env = make(task="sort", action_space="ee_pose")
        obs, _ = env.reset(seed=0)
        target = obs["ee_pose"][:3] + np.array([0.02, 0.0, -0.02])
        action = np.r_[target, sign * obs["ee_pose"][3:7], 0.0]
        joints.append(env.step(action.astype(np.float32))[4]["joint_action"])
    np.testing.assert_allclose(joints[0], joints[1], atol=1e-5)


def test_truncation_at_step_limit(make) -> None:
    env = make(task="push_button", action_space="joint", max_episode_steps=3)
    _, info = env.reset(seed=0)
    truncated = [env.step(info["joint_action"])[3] for _ in range(3)]
    assert truncated == [False, False, True] and env._max_episode_steps == 3


def test_shadows_lighting_switches_lights(make) -> None:
    default, shadows = (
        make(task="basketball", lighting="default"),
        make(task="basketball", lighting="shadows"),
    )
    assert default.model.light_active.tolist() == [1, 0, 0, 0]
    assert shadows.model.light_active.tolist() == [0, 1, 1, 1]
    img_d, img_s = default.reset(seed=0)[0]["pixels"]["wrist"], shadows.reset(seed=0)[0]["pixels"]["wrist"]
    assert np.abs(img_d.astype(int) - img_s.astype(int)).mean() > 5
