"""Scripted experts: they succeed, and their motion is smooth and human-paced."""

import numpy as np
import pytest

from lerobot_ghcbc.experts import make_expert
from lerobot_ghcbc.experts.base import Waypoint, hand_yaw, min_jerk, nearest_equivalent_yaw, top_down_quat
from lerobot_ghcbc.quaternion import quat_angle, slerp

# At 20 Hz: 0.1 rad per step = 2 rad/s, well below the Sawyer's 1.7-3.5 rad/s joint speed limits.
MAX_JOINT_STEP_RAD = 0.1
MAX_EE_SPEED = 0.5  # m/s, the fastest segment of any expert
SEEDS = range(100, 104)  # not the demo seeds 0..49


def test_min_jerk_and_slerp_endpoints():
    tau = np.linspace(0, 1, 11)
    s = min_jerk(tau)
    assert s[0] == 0 and s[-1] == 1 and np.all(np.diff(s) > 0)
    q0, q1 = top_down_quat(0.0), top_down_quat(np.pi / 3)
    q = slerp(q0, q1, s)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1, atol=1e-12)
    assert quat_angle(q[0], q0) < 1e-6 and quat_angle(q[-1], q1) < 1e-6
    assert hand_yaw(q1) == pytest.approx(np.pi / 3)
    assert nearest_equivalent_yaw(1.4, 0.0, np.pi / 2) == pytest.approx(1.4 - np.pi / 2)


def test_trajectory_respects_speed_cap_and_pauses():
    expert = make_expert("sort")
    q = top_down_quat(0.0)
    plan = expert.trajectory(
        [Waypoint(np.zeros(3), q, 0.0), Waypoint(np.array([0.3, 0, 0]), q, 1.0, max_speed=0.2, pause_s=0.5)],
        0.05,
    )
    speed = np.linalg.norm(np.diff(plan[:, :3], axis=0), axis=1) / 0.05
    assert speed.max() <= 0.2 * 1.01
    np.testing.assert_allclose(plan[-1, :3], [0.3, 0, 0], atol=1e-6)
    assert np.all(plan[:, 7] == 1.0) and np.all(plan[-10:, :3] == plan[-1, :3])


# Basketball seeds 100 and 103 once moved right_j2 by 0.17-0.19 rad in one step over the rim (elbow
# singularity of a straight-down hand at the far reach); the expert now leans the hand outward there.
@pytest.mark.slow
@pytest.mark.parametrize("task", ["sort", "push_button", "basketball"])
def test_expert_succeeds_smoothly(task):
    pytest.importorskip("mujoco")
    from lerobot_ghcbc.envs.sawyer_env import SawyerEnv

    # The expert's own horizon, not the env's truncation limit (sized from these lengths).
    env = SawyerEnv(task=task, action_space="ee_pose", render_mode="rgb_array", max_episode_steps=300)
    expert = make_expert(task)
    for seed in SEEDS:
        obs, _ = env.reset(seed=seed)
        expert.reset(env, obs)
        joints, actions = [obs["agent_pos"][:7]], []
        terminated = truncated = False
        while not (terminated or truncated):
            actions.append(expert.act(obs))
            obs, _, terminated, truncated, info = env.step(actions[-1])
            joints.append(obs["agent_pos"][:7])
        assert info["is_success"], f"{task} seed {seed}"
        assert np.abs(np.diff(joints, axis=0)).max() < MAX_JOINT_STEP_RAD
        ee_speed = np.linalg.norm(np.diff(np.stack(actions)[:, :3], axis=0), axis=1) / env.control_dt
        assert ee_speed.max() <= MAX_EE_SPEED * 1.01
        quats = np.stack(actions)[:, 3:7]
        assert np.all(np.sum(quats[1:] * quats[:-1], axis=1) > 0.99)  # continuous, no sign flips
    env.close()


@pytest.mark.parametrize("task", ["sort", "push_button", "basketball"])
def test_observed_ee_quaternion_never_flips_sign(task):
    """ee_pose[3:7] is signed into the home orientation's hemisphere: continuous through top-down grasps."""
    pytest.importorskip("mujoco")
    from lerobot_ghcbc.envs.sawyer_env import HOME_EE_QUAT, SawyerEnv

    env = SawyerEnv(task=task, action_space="ee_pose", render_mode="rgb_array", max_episode_steps=300)
    expert = make_expert(task)
    obs, _ = env.reset(seed=SEEDS[0])
    expert.reset(env, obs)
    quats = [obs["ee_pose"][3:7]]
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, _ = env.step(expert.act(obs))
        quats.append(obs["ee_pose"][3:7])
    env.close()
    quats = np.stack(quats).astype(np.float64)
    np.testing.assert_allclose(np.linalg.norm(quats, axis=1), 1.0, atol=1e-5)
    assert np.all(np.sum(quats[1:] * quats[:-1], axis=1) > 0)  # no sign flips between steps
    assert np.all(quats @ HOME_EE_QUAT > 0)  # all in the home hemisphere
    # The old w >= 0 rule would have flipped here: the hand points down, so w ~ 0.
    assert np.abs(quats[:, 3]).min() < 0.05
