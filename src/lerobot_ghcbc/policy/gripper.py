"""The gripper toggle rule as the policy package imports it; defined in :mod:`lerobot_ghcbc.segments`.

The rule is shared with the recorder and ``lerobot-ghcbc-annotate`` (the datasets package), so it
lives in a module that neither package owns.
"""

from lerobot_ghcbc.segments import (
    DEFAULT_CLOSE_THRESHOLD,
    DEFAULT_OPEN_THRESHOLD,
    check_thresholds,
    gripper_hysteresis,
    toggle_steps,
)

__all__ = [
    "DEFAULT_CLOSE_THRESHOLD",
    "DEFAULT_OPEN_THRESHOLD",
    "check_thresholds",
    "gripper_hysteresis",
    "toggle_steps",
]
