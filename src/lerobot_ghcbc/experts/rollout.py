"""The expert rollout loop, once: the recorder and the expert evaluation both iterate over it."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from lerobot_ghcbc.experts.base import WaypointExpert


@dataclass(frozen=True)
class Step:
    """One control step: the observation the action was taken from, the action, and what followed."""

    obs: dict[str, Any]
    action: np.ndarray  # (8,) float32 EE-pose action of the expert
    next_obs: dict[str, Any]
    info: dict[str, Any]  # the env's step info: is_success, joint_action (applied joint targets), IK errors
    terminated: bool  # success
    truncated: bool  # the env's step limit


def rollout(env: gym.Env, expert: WaypointExpert, seed: int) -> Iterator[Step]:
    """Reset ``env`` with ``seed``, plan ``expert`` on it and yield every step until the episode ends.

    The episode ends at success (``terminated``) or at the env's own step limit (``truncated``: the
    Sawyer env truncates itself, see ``SawyerEnv(max_episode_steps=...)``), so the loop needs no limit.
    ``env`` may be wrapped; the expert plans from ``env.unwrapped`` (its privileged state).
    """
    obs, _ = env.reset(seed=seed)
    expert.reset(env.unwrapped, obs)
    while True:
        action = np.asarray(expert.act(obs), dtype=np.float32)
        next_obs, _, terminated, truncated, info = env.step(action)
        yield Step(obs, action, next_obs, info, bool(terminated), bool(truncated))
        if terminated or truncated:
            return
        obs = next_obs


__all__ = ["Step", "rollout"]
