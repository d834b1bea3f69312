"""Success detectors and randomisation of the three tasks, checked by placing objects via qpos."""

import pytest

pytest.importorskip("mujoco")

import mujoco
import numpy as np

from lerobot_ghcbc.envs.sawyer_env import SawyerEnv
from lerobot_ghcbc.envs.tasks.sort import BLOCK_SIZE


@pytest.fixture
def env_for():
    envs: list[SawyerEnv] = []

    def _make(task: str, seed: int = 0) -> SawyerEnv:
        env = SawyerEnv(task=task, action_space="joint")
        env.reset(seed=seed)
        envs.append(env)
        return env

    yield _make
    for env in envs:
        env.close()


def _place_block(env: SawyerEnv, block: int, pos: np.ndarray) -> None:
    env._task.set_free_pose(env.data, f"block_{block}", pos, np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(env.model, env.data)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sort_success_only_in_target_box(env_for, seed: int) -> None:
    env = env_for("sort", seed)
    task = env._task
    assert not task.is_success(env.data)
    wrong_box = 1 - task.target_box
    _place_block(env, task.target_block, env.data.body(f"box_{wrong_box}").xpos + np.array([0, 0, 0.025]))
    assert not task.is_success(env.data)
    _place_block(
        env, task.target_block, env.data.body(f"box_{task.target_box}").xpos + np.array([0, 0, 0.025])
    )
    assert task.is_success(env.data)
    assert (
        f"{task.block_colour} block" in env.task_description
        and f"{task.box_colour} box" in env.task_description
    )


@pytest.mark.parametrize("seed", range(6))
def test_sort_target_is_identifiable_by_colour(env_for, seed: int) -> None:
    # The policies never see the task text, so the target must be told apart by its colour alone.
    from lerobot_ghcbc.envs.tasks.base import COLOURS
    from lerobot_ghcbc.envs.tasks.sort import TARGET_BLOCK_COLOUR, TARGET_BOX_COLOUR

    env = env_for("sort", seed)
    task = env._task
    block_rgba = [tuple(env.model.geom(f"block_{i}").rgba) for i in range(3)]
    box_rgba = [tuple(env.model.geom(f"box_{i}_floor").rgba) for i in range(2)]
    target_block, target_box = (pytest.approx(COLOURS[c]) for c in (TARGET_BLOCK_COLOUR, TARGET_BOX_COLOUR))
    assert [rgba == target_block for rgba in block_rgba] == [i == task.target_block for i in range(3)]
    assert [rgba == target_box for rgba in box_rgba] == [i == task.target_box for i in range(2)]
    assert len(set(block_rgba)) == 3
    assert env.task_description == f"put the {TARGET_BLOCK_COLOUR} block in the {TARGET_BOX_COLOUR} box"


def test_sort_distractor_in_target_box_is_no_success(env_for) -> None:
    env = env_for("sort")
    task = env._task
    distractor = (task.target_block + 1) % 3
    _place_block(env, distractor, env.data.body(f"box_{task.target_box}").xpos + np.array([0, 0, 0.025]))
    assert not task.is_success(env.data)


@pytest.mark.parametrize("seed", range(10))
def test_sort_layout_respects_table1(env_for, seed: int) -> None:
    state = env_for("sort", seed).privileged_state()
    xy = state["block_positions"][:, :2]
    for i in range(3):
        for j in range(i):
            assert np.linalg.norm(xy[i] - xy[j]) >= BLOCK_SIZE * np.sqrt(2) + 0.01


def test_button_success_after_3mm(env_for) -> None:
    env = env_for("push_button")
    adr = env.model.joint("button").qposadr[0]
    env.data.qpos[adr] = 0.002
    mujoco.mj_forward(env.model, env.data)
    assert not env._task.is_success(env.data)
    env.data.qpos[adr] = 0.005
    mujoco.mj_forward(env.model, env.data)
    assert env._task.is_success(env.data)
    assert env.privileged_state()["press_depth"][0] == pytest.approx(0.005)


def test_ball_in_hoop_success_and_beside_no(env_for) -> None:
    env = env_for("basketball", seed=4)
    rim = env.privileged_state()["hoop_rim_pos"]
    assert not env._task.is_success(env.data)
    env._task.set_free_pose(env.data, "ball", rim + np.array([0.15, 0.0, -0.05]), np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(env.model, env.data)
    assert not env._task.is_success(env.data)
    # Dropped just above the rim, the ball falls into the net and stays in the success volume.
    env._task.set_free_pose(env.data, "ball", rim + np.array([0.0, 0.0, 0.03]), np.array([1.0, 0, 0, 0]))
    mujoco.mj_forward(env.model, env.data)
    hold = env.data.qpos[env._arm_qpos].astype(np.float32)
    terminated = [env.step(np.r_[hold, 0.0].astype(np.float32))[2] for _ in range(20)]
    assert terminated[-1] and env._task.is_success(env.data)


@pytest.mark.parametrize("task", ["sort", "basketball"])
def test_goal_opening_centre_leads_into_the_success_volume(env_for, task: str) -> None:
    """A small object just below the goal opening's centre succeeds; one just outside its points does not."""
    env = env_for(task, seed=3)
    opening = env.privileged_state()["goal_opening"]
    assert opening.shape == (5, 3)
    body = "ball" if task == "basketball" else f"block_{env._task.target_block}"
    centre, edge = opening[0], opening[1]
    for pos, inside in ((centre, True), (centre + 1.2 * (edge - centre), False)):
        env._task.set_free_pose(env.data, body, pos - [0, 0, 0.02], np.array([1.0, 0, 0, 0]))
        mujoco.mj_forward(env.model, env.data)
        assert env._task.is_success(env.data) is inside
