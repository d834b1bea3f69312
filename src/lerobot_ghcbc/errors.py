"""How a bad input reaches the user: one line naming the argument, the value and the fix, no traceback.

Two paths:
- our own CLIs (record, annotate, view, robustness, blind-floor, presets) catch :class:`UsageError`
  (and the ``ValueError`` / :class:`GHCBCConfigError` of the configs) in ``main()`` and print
  ``<prog>: error: <message>`` via :func:`fail`;
- ``lerobot-train`` / ``lerobot-eval`` build our configs (``GHCBCConfig``, ``SawyerEnvConfig``)
  through draccus inside ``lerobot.configs.parser.wrap``. Their ``__post_init__`` raises
  :class:`GHCBCConfigError`, a draccus ``DecodingError``: draccus passes it through (it rewraps
  only ``TypeError`` / ``ValueError`` into an opaque "Couldn't instantiate class ..."), and
  ``wrap`` prints ``error: <message>`` and exits 1, with no traceback. Where the config is a
  ``X | None`` field (lerobot-train's ``--policy`` / ``--env``) draccus's union decoder puts one
  line before it ("Could not decode the value into any of the given types:"); the last line is
  ours. A Python caller that builds a bad config gets the same exception and the same message.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import re
import sys
from collections.abc import Callable
from typing import Any, TypeVar

from draccus.utils import DecodingError

F = TypeVar("F", bound=Callable[..., Any])

USAGE_EXIT_CODE = 2  # argparse's exit status for a bad argument


class UsageError(ValueError):
    """A bad command-line value; the message names the flag, the value found and what is expected."""


class GHCBCConfigError(DecodingError):
    """A bad value of a GHCBC config (``--policy.*`` of ``--policy.type=ghcbc``, ``--env.*`` of
    ``--env.type=ghcbc_sawyer``): one line naming ``--<prefix>.<field>=<value>`` and the fix.

    It is deliberately *not* a ``ValueError``: draccus catches ``TypeError`` / ``ValueError`` from
    ``__post_init__`` and replaces them with a ``ParsingError`` that LeRobot does not catch (a
    traceback ending in "Couldn't instantiate class"). Catch it by name.

    ``key_path`` is empty on purpose: a config cannot know where it is nested (``policy``,
    ``env``), and draccus's union decoder raises ``ValueError`` on a ``DecodingError`` whose key path
    does not start with its own; the flag is spelt in the message instead. ``field`` names the
    config field, where one is to blame.
    """

    def __init__(self, message: str, field: str | None = None) -> None:
        super().__init__((), one_line(message))
        self.field = field


def fail(prog: str, error: BaseException | str) -> int:
    """Print ``<prog>: error: <message>`` as the last line on stderr; returns the exit status."""
    print(f"{prog}: error: {one_line(str(error))}", file=sys.stderr)
    return USAGE_EXIT_CODE


def one_line(message: str) -> str:
    return " ".join(message.split())


def as_cli_flags(
    message: str, prefix: str, field_names: list[str], aliases: dict[str, str] | None = None
) -> str:
    """Spell ``field=value`` and ``<prefix>.field`` of a config message as the flag ``--<prefix>.field``.

    ``aliases`` maps a name used in a shared message (``open_threshold``) to its field
    (``gripper_open_threshold``).
    """
    aliases = {**{name: name for name in field_names}, **(aliases or {})}
    names = "|".join(sorted(map(re.escape, aliases), key=len, reverse=True))
    pattern = rf"(?<![\w.\-])(?:{re.escape(prefix)}\.({names})\b|({names})(?==))"
    return re.sub(pattern, lambda m: f"--{prefix}.{aliases[m.group(1) or m.group(2)]}", message)


def config_errors(prefix: str, aliases: dict[str, str] | None = None) -> Callable[[F], F]:
    """Decorate a config method whose checks raise ``ValueError`` (the shared checks of
    :mod:`lerobot_ghcbc.world`, :mod:`lerobot_ghcbc.segments` raise those): re-raise each as
    :class:`GHCBCConfigError` with the fields spelt as flags ``--<prefix>.<field>``."""

    def decorate(method: F) -> F:
        @functools.wraps(method)
        def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
            try:
                return method(self, *args, **kwargs)
            except ValueError as error:
                names = [f.name for f in dataclasses.fields(self)] if dataclasses.is_dataclass(self) else []
                message = as_cli_flags(str(error), prefix, names, aliases)
                blamed = re.search(rf"--{re.escape(prefix)}\.(\w+)", message)
                raise GHCBCConfigError(message, blamed and blamed.group(1)) from error

        return wrapper  # type: ignore[return-value]

    return decorate


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Show ``(default: X)`` only where there is a default: not for required flags or ``None``."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.required or action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)
