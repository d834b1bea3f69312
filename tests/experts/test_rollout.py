"""The one rollout loop: chained steps, the env's own step limit, determinism."""

import itertools

import numpy as np
import pytest

pytest.importorskip("mujoco")

from lerobot_ghcbc.envs.sawyer_env import SawyerEnv
from lerobot_ghcbc.experts import make_expert
from lerobot_ghcbc.experts.rollout import rollout


def test_rollout_chains_steps_and_stops_at_the_env_limit() -> None:
    env = SawyerEnv(task="push_button", max_episode_steps=6)
    expert = make_expert("push_button")
    try:
        steps = list(rollout(env, expert, seed=0))
        again = list(rollout(env, expert, seed=0))
    finally:
        env.close()
    assert len(steps) == 6 and steps[-1].truncated and not any(s.terminated for s in steps)
    assert not any(s.truncated for s in steps[:-1])
    for before, after in itertools.pairwise(steps):
        assert before.next_obs is after.obs
    assert all(s.action.dtype == np.float32 and s.action.shape == (8,) for s in steps)
    np.testing.assert_array_equal(np.stack([s.action for s in steps]), np.stack([s.action for s in again]))
    np.testing.assert_array_equal(steps[-1].next_obs["agent_pos"], again[-1].next_obs["agent_pos"])
