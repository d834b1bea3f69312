"""Does a checkpoint fit the env it is evaluated in? The check lives with the env config that runs
it (:mod:`lerobot_ghcbc.envs.checkpoint_fit`); re-exported here for the evaluation tools."""

from lerobot_ghcbc.envs.checkpoint_fit import (
    CheckpointNeeds,
    EnvMismatchError,
    check_checkpoint_env,
    check_cli_checkpoint,
    mismatches,
    read_checkpoint,
)

__all__ = [
    "CheckpointNeeds",
    "EnvMismatchError",
    "check_checkpoint_env",
    "check_cli_checkpoint",
    "mismatches",
    "read_checkpoint",
]
