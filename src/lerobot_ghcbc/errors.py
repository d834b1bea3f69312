"""How a bad input reaches the user: one line naming the argument, the value and the fix, no traceback.

Two paths:
- our own CLIs (record, annotate, view, presets) catch :class:`UsageError` (and the ``ValueError``s
  of the configs) in ``main()`` and print ``<prog>: error: <message>`` via :func:`fail`;
- ``lerobot-train`` / ``lerobot-eval`` build our configs through draccus, which replaces any
  ``ValueError`` raised in ``__post_init__`` by "Couldn't instantiate class GHCBCConfig" (and
  LeRobot prints only that, or a traceback for the env config). :func:`surface_config_errors`
  wraps ``__post_init__`` / ``validate_features``: inside a LeRobot CLI it exits with the message
  as one line (as argparse does for a bad flag); everywhere else the ``ValueError`` is raised unchanged.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import re
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

F = TypeVar("F", bound=Callable[..., Any])

# Every LeRobot CLI (lerobot-train, lerobot-eval, ...) parses and runs inside this public decorator module.
LEROBOT_CLI_MODULE = "lerobot.configs.parser"
USAGE_EXIT_CODE = 2  # argparse's exit status for a bad argument


class UsageError(ValueError):
    """A bad command-line value; the message names the flag, the value found and what is expected."""


def fail(prog: str, error: BaseException | str) -> int:
    """Print ``<prog>: error: <message>`` as the last line on stderr; returns the exit status."""
    print(f"{prog}: error: {one_line(str(error))}", file=sys.stderr)
    return USAGE_EXIT_CODE


def one_line(message: str) -> str:
    return " ".join(message.split())


def in_lerobot_cli() -> bool:
    """True while a LeRobot command-line entry point (``lerobot.configs.parser.wrap``) is on the stack."""
    return any(
        frame.f_globals.get("__name__") == LEROBOT_CLI_MODULE for frame, _ in traceback.walk_stack(None)
    )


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


def surface_config_errors(prefix: str, aliases: dict[str, str] | None = None) -> Callable[[F], F]:
    """Decorate a config method that raises ``ValueError`` so that, under ``lerobot-train`` /
    ``lerobot-eval``, the error ends the run as one line ``<prog>: error: --<prefix>.<field>=...``."""

    def decorate(method: F) -> F:
        @functools.wraps(method)
        def wrapper(self: Any, *args: Any, **kwargs: Any) -> Any:
            try:
                return method(self, *args, **kwargs)
            except ValueError as error:
                if not in_lerobot_cli():
                    raise
                names = [f.name for f in dataclasses.fields(self)] if dataclasses.is_dataclass(self) else []
                message = as_cli_flags(str(error), prefix, names, aliases)
                # SystemExit passes through draccus's `except Exception` and ends without a traceback.
                raise SystemExit(fail(Path(sys.argv[0]).name, message)) from None

        return wrapper  # type: ignore[return-value]

    return decorate


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Show ``(default: X)`` only where there is a default: not for required flags or ``None``."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.required or action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)
