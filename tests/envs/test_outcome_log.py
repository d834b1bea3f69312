"""The env's outcome log: one line per seeded episode, none for Gymnasium's bare autoresets."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("mujoco")

import numpy as np

from lerobot_ghcbc.envs.configuration_sawyer import SawyerEnvConfig
from lerobot_ghcbc.envs.outcomes import OUTCOMES_FILE
from lerobot_ghcbc.envs.sawyer_env import SawyerEnv


def _run_to_end(env: SawyerEnv, seed: int | None, options: dict | None = None) -> dict:
    obs, _ = env.reset(seed=seed, options=options)
    hold = np.r_[obs["agent_pos"][:7], 0.0].astype(np.float32)
    while True:
        _, _, terminated, truncated, info = env.step(hold)
        if terminated or truncated:
            return info


def test_one_line_per_seeded_episode(tmp_path: Path) -> None:
    log = tmp_path / OUTCOMES_FILE
    env = SawyerEnv(
        task="sort", action_space="joint", max_episode_steps=3, outcome_log=log, lighting="dimmer"
    )
    _run_to_end(env, seed=5)
    _run_to_end(env, seed=None)  # gymnasium's autoreset: not an evaluated episode
    _run_to_end(env, seed=None, options={"lerobot_new_rollout": True})  # LeRobot rollout without seeds
    env.step(np.r_[env.data.qpos[:7], 0.0].astype(np.float32))  # stepping past the end logs nothing more
    env.close()
    records = [json.loads(line) for line in log.read_text().splitlines()]
    assert [r["seed"] for r in records] == [5, None]
    assert records[0] == {
        "seed": 5, "task": "sort", "outcome": "no_grasp", "steps": 3, "action_space": "joint",
        "lighting": "dimmer", "distractor_colours": "seen", "camera_jitter_mm": 0.0, "camera_jitter_deg": 0.0,
        "table_texture": "default", "image_size": [120, 160], "held_over_goal": False,
    }  # fmt: skip


def test_config_log_is_off_outside_lerobot_eval_and_explicit_paths_start_fresh(tmp_path: Path) -> None:
    assert (
        SawyerEnvConfig().resolved_outcome_log() is None
    )  # no --policy.path / --output_dir on the command line
    assert SawyerEnvConfig(outcome_log="off").resolved_outcome_log() is None
    log = tmp_path / "sub" / "log.jsonl"
    cfg = SawyerEnvConfig(task="push_button", episode_length=2, outcome_log=str(log))
    for _ in range(2):  # a second evaluation replaces the first one's lines
        vec = cfg.create_envs(n_envs=1)["ghcbc_sawyer"][0]
        obs, _ = vec.reset(seed=[7])
        for _ in range(2):
            vec.step(np.r_[obs["ee_pose"][0][:7], 0.0][None].astype(np.float32))
        vec.close()
    assert [json.loads(line)["seed"] for line in log.read_text().splitlines()] == [7]
