"""The one place this plugin reaches into LeRobot internals, with a version guard.

GHCBC's per-frame annotations (``ghcbc.reference_state`` ...) are not ``observation.*`` keys, and
LeRobot's ``batch_to_transition`` keeps only ``observation.*``, ``action``, ``*_is_pad`` and a
fixed tuple of complementary keys, so it would drop them before any processor step runs. Pipelines
loaded with ``from_pretrained`` always use the stock converters, so no public argument reaches
them; appending our keys to that tuple (``lerobot.processor.converters._COMPLEMENTARY_KEYS``) is
the smallest workaround. The alternative (renaming the annotations to ``observation.*`` features
excluded from the pose inputs) would change every recorded dataset and checkpoint.
``tests/policy/test_lerobot_compat.py`` fails loudly on a LeRobot release where this breaks.
"""

import importlib.metadata

from lerobot.processor import converters

TESTED_LEROBOT = "0.6"  # the minor series this workaround was verified against (pyproject pins it)


def lerobot_version() -> str:
    return importlib.metadata.version("lerobot")


def carry_complementary_keys(keys: tuple[str, ...]) -> None:
    """Make LeRobot's batch <-> transition converters keep ``keys`` as complementary data."""
    current = getattr(converters, "_COMPLEMENTARY_KEYS", None)
    if not isinstance(current, tuple):
        raise ImportError(
            f"lerobot {lerobot_version()} has no tuple lerobot.processor.converters._COMPLEMENTARY_KEYS "
            f"(tested with {TESTED_LEROBOT}.x): GHCBC's annotations would be dropped; install "
            f"'lerobot>={TESTED_LEROBOT},<0.7' or update lerobot_ghcbc.policy.lerobot_compat."
        )
    converters._COMPLEMENTARY_KEYS = (*current, *(key for key in keys if key not in current))
