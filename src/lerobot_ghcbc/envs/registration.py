"""The gymnasium ids ``lerobot_ghcbc/<task>-v0``, registered with string entry points.

A string entry point means MuJoCo (the ``sim`` extra) is imported only when an env is made.
"""

from __future__ import annotations

import gymnasium as gym

from lerobot_ghcbc.constants import GYM_NAMESPACE
from lerobot_ghcbc.world import TASKS

ENTRY_POINT = "lerobot_ghcbc.envs.sawyer_env:SawyerEnv"


def gym_id(task: str) -> str:
    """``lerobot_ghcbc/<task>-v0``."""
    return f"{GYM_NAMESPACE}/{task}-v0"


def register_gym_ids() -> None:
    """Register ``lerobot_ghcbc/<task>-v0`` for every task (idempotent)."""
    for task in TASKS:
        if gym_id(task) not in gym.registry:
            # No max_episode_steps here: the env truncates itself at its per-task step limit.
            gym.register(id=gym_id(task), entry_point=ENTRY_POINT, kwargs={"task": task})


__all__ = ["ENTRY_POINT", "gym_id", "register_gym_ids"]
