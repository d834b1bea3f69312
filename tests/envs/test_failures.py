"""Failure categories (issue 13): scripted rollouts that fail on purpose end with the category they act out.

Each rollout edits the task's scripted expert (drops the block, picks a distractor, presses the housing,
...) and runs it through the env; ``info["outcome"]`` at the last step must name what happened.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

import numpy as np

from lerobot_ghcbc.envs.outcomes import FAILURE_CATEGORIES, SUCCESS
from lerobot_ghcbc.envs.sawyer_env import SawyerEnv
from lerobot_ghcbc.envs.tasks.sort import BOX_WIDTH
from lerobot_ghcbc.experts import make_expert
from lerobot_ghcbc.experts.base import GRIPPER_OPEN, Waypoint, raised
from lerobot_ghcbc.experts.push_button import FINGERTIP_BELOW_PINCH
from lerobot_ghcbc.quaternion import xyzw_to_wxyz

SETTLE_STEPS = 25  # held after the plan, so a released object lands before the episode ends
Plan = Callable[[SawyerEnv, dict, np.ndarray], list[Waypoint]]


def rollout(task: str, plan: Plan, seed: int = 0, outcome_log: Path | None = None) -> tuple[str, SawyerEnv]:
    """Run ``plan(env, privileged_state, ee_pose)``'s waypoints, then hold; return the final outcome."""
    env = SawyerEnv(task=task, action_space="ee_pose", max_episode_steps=1000, outcome_log=outcome_log)
    obs, _ = env.reset(seed=seed)
    ee = np.asarray(obs["ee_pose"], dtype=np.float64)
    expert = make_expert(task)
    start = Waypoint(ee[:3], ee[3:7], GRIPPER_OPEN)
    actions = expert.trajectory([start, *plan(env, env.privileged_state(), ee)], env.control_dt)
    env._max_episode_steps = len(actions) + SETTLE_STEPS
    info: dict = {}
    for t in range(env._max_episode_steps):
        _, _, terminated, truncated, info = env.step(actions[min(t, len(actions) - 1)])
        if terminated or truncated:
            break
    env.close()
    return info["outcome"], env


def expert_plan(task: str, edit: Callable[[SawyerEnv, dict], None] | None = None) -> Plan:
    """The task's expert waypoints, planned from a privileged state edited by ``edit`` (a lie about the scene)."""

    def plan(env: SawyerEnv, state: dict, ee: np.ndarray) -> list[Waypoint]:
        if edit is not None:
            edit(env, state)
        return make_expert(task).waypoints(state, ee)

    return plan


def idle(env: SawyerEnv, state: dict, ee: np.ndarray) -> list[Waypoint]:
    return [Waypoint(ee[:3], ee[3:7], GRIPPER_OPEN, pause_s=0.5)]


def first(task: str, n: int, *then: Callable[[list[Waypoint], dict], Waypoint]) -> Plan:
    """The expert's first ``n`` waypoints, then waypoints built from them by ``then``."""

    def plan(env: SawyerEnv, state: dict, ee: np.ndarray) -> list[Waypoint]:
        wps = make_expert(task).waypoints(state, ee)[:n]
        for make in then:
            wps.append(make(wps, state))
        return wps

    return plan


def open_here(wps: list[Waypoint], state: dict) -> Waypoint:
    return Waypoint(wps[-1].position, wps[-1].quat, GRIPPER_OPEN, pause_s=0.5)


# -- sort ---------------------------------------------------------------------------------------------
def _other_box(env: SawyerEnv, state: dict) -> None:
    body = env.data.body(f"box_{1 - env._task.target_box}")
    state["target_box_pos"] = body.xpos.copy()
    state["target_box_quat"] = env._task.body_pose(env.data, body.name)[1]


def _distractor(env: SawyerEnv, state: dict) -> None:
    name = f"block_{(env._task.target_block + 1) % 3}"
    state["target_block_pos"], state["target_block_quat"] = env._task.body_pose(env.data, name)


def _beside_box(wps: list[Waypoint], state: dict) -> Waypoint:
    # Over the box's long wall, 35 mm outside it: close enough to count as "missed", outside the box.
    box_y = _rotate(state["target_box_quat"], np.array([0.0, 1.0, 0.0]))
    pos = np.r_[(state["target_box_pos"] + box_y * (BOX_WIDTH / 2 + 0.035))[:2], wps[-1].position[2] - 0.1]
    return Waypoint(pos, wps[-1].quat, wps[-1].gripper, max_speed=0.3, pause_s=0.1)


def _rotate(q_xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    import mujoco

    out = np.empty(3)
    mujoco.mju_rotVecQuat(out, v, xyzw_to_wxyz(q_xyzw))
    return out


SORT_CASES: dict[str, Plan] = {
    SUCCESS: expert_plan("sort"),
    "no_grasp": idle,
    "grasped_distractor": expert_plan("sort", _distractor),
    "wrong_box": expert_plan("sort", _other_box),
    # Waypoints: 0 approach, 1 descend, 2 close, 3 lift, 4 carry over the box, 5 lower, 6 open, 7 retreat.
    "dropped": first("sort", 4, open_here),
    "missed_box": first("sort", 5, _beside_box, open_here),
    "timeout": first("sort", 5),
}


# -- push_button ----------------------------------------------------------------------------------------
def _press(depth: float, corner: float = 0.0, retract: bool = True) -> Plan:
    """Press the closed fingertips ``depth`` m into the cap's top face or, with ``corner`` > 0, into the
    housing's top face that far (m) off the centre along the housing's diagonal, clear of the cap."""

    def plan(env: SawyerEnv, state: dict, ee: np.ndarray) -> list[Waypoint]:
        above, _, back = make_expert("push_button").waypoints(state, ee)
        touch = raised(state["button_pos"], FINGERTIP_BELOW_PINCH)
        if corner:  # the housing's top is 20 mm below the cap's
            touch = touch + _rotate(state["button_quat"], np.array([1.0, 1.0, 0.0]) * corner / np.sqrt(2))
            touch = raised(touch, -0.02)
        above = Waypoint(raised(touch, 0.06), above.quat, above.gripper, max_speed=0.5)
        press = Waypoint(raised(touch, -depth), above.quat, above.gripper, max_speed=0.15, pause_s=0.3)
        return [above, press, back] if retract else [above, press]

    return plan


PUSH_CASES: dict[str, Plan] = {
    SUCCESS: expert_plan("push_button"),
    "no_press": idle,
    "weak_press": _press(depth=0.002),
    "timeout": _press(depth=0.002, retract=False),
    "missed_cap": _press(depth=0.002, corner=0.052),
}


# -- basketball -------------------------------------------------------------------------------------------
def _beside_hoop(wps: list[Waypoint], state: dict) -> Waypoint:
    # 100 mm from the rim's centre towards the robot base, at the carry height: outside the rim, near it.
    rim = state["hoop_rim_pos"]
    inward = -np.r_[rim[:2], 0.0] / np.linalg.norm(rim[:2])
    return Waypoint(
        wps[-1].position + inward * 0.1, wps[-1].quat, wps[-1].gripper, max_speed=0.3, pause_s=0.1
    )


BASKETBALL_CASES: dict[str, Plan] = {
    SUCCESS: expert_plan("basketball"),
    "no_grasp": idle,
    # Waypoints: 0 over the ball, 1 approach, 2 descend, 3 close, 4 lift, 5 over the hoop, 6 lower, 7 open.
    "dropped": first("basketball", 5, open_here),
    "missed_hoop": first("basketball", 6, _beside_hoop, open_here),
    "timeout": first("basketball", 5),
}

CASES = {"sort": SORT_CASES, "push_button": PUSH_CASES, "basketball": BASKETBALL_CASES}


@pytest.mark.slow
@pytest.mark.parametrize(
    ("task", "category"), [(task, category) for task, cases in CASES.items() for category in cases]
)
def test_scripted_rollout_ends_with_its_category(task: str, category: str) -> None:
    outcome, _ = rollout(task, CASES[task][category])
    assert outcome == category


@pytest.mark.parametrize("task", list(CASES))
def test_every_category_has_a_scripted_rollout(task: str) -> None:
    assert set(CASES[task]) == {SUCCESS, *FAILURE_CATEGORIES[task]}


def test_outcome_only_at_the_episode_end() -> None:
    env = SawyerEnv(task="push_button", action_space="joint", max_episode_steps=3)
    obs, info = env.reset(seed=0)
    assert "outcome" not in info
    hold = np.r_[obs["agent_pos"][:7], 0.0].astype(np.float32)
    infos = [env.step(hold)[-1] for _ in range(3)]
    env.close()
    assert ["outcome" in i for i in infos] == [False, False, True]
    assert infos[-1]["outcome"] == "no_press"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("task", "plan", "over_goal"),
    [
        ("sort", first("sort", 5), True),  # carried over the target box, never lowered nor opened
        ("sort", first("sort", 4), False),  # lifted above the tray
        ("basketball", first("basketball", 6), True),  # over the hoop
        ("basketball", first("basketball", 5), False),  # lifted where it lay
    ],
)
def test_outcome_log_tells_timeouts_over_the_goal(
    task: str, plan: Plan, over_goal: bool, tmp_path: Path
) -> None:
    log = tmp_path / "outcomes.jsonl"
    outcome, _ = rollout(task, plan, seed=3, outcome_log=log)
    (record,) = [json.loads(line) for line in log.read_text().splitlines()]
    assert (outcome, record["outcome"], record["held_over_goal"]) == ("timeout", "timeout", over_goal)


def test_push_button_has_no_goal_to_hold_over(tmp_path: Path) -> None:
    log = tmp_path / "outcomes.jsonl"
    rollout("push_button", idle, seed=3, outcome_log=log)
    assert json.loads(log.read_text())["held_over_goal"] is None
