"""The Sawyer simulation: gym ids and the LeRobot env config, registered without importing mujoco.

``register()`` is called by ``lerobot_ghcbc/__init__.py``; the gym ids use string entry points so
that MuJoCo (the ``sim`` extra) is only imported when an env is actually made.
"""

from __future__ import annotations

import gymnasium as gym

from lerobot_ghcbc.constants import GYM_NAMESPACE, TASKS

ENTRY_POINT = "lerobot_ghcbc.envs.sawyer_env:SawyerEnv"


def gym_id(task: str) -> str:
    return f"{GYM_NAMESPACE}/{task}-v0"


def register() -> None:
    """Register ``lerobot_ghcbc/<task>-v0`` for every task and the ``ghcbc_sawyer`` EnvConfig (idempotent)."""
    from lerobot_ghcbc.envs import configuration_sawyer  # noqa: F401  (registers the EnvConfig)

    for task in TASKS:
        if gym_id(task) not in gym.registry:
            # No max_episode_steps here: the env truncates itself at its per-task step limit.
            gym.register(id=gym_id(task), entry_point=ENTRY_POINT, kwargs={"task": task})


__all__ = ["ENTRY_POINT", "gym_id", "register"]
