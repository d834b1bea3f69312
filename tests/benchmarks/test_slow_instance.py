"""benchmarks/slow_instance.py: the command gets only its share of the CPU, and its exit status."""

from __future__ import annotations

import resource
import sys
import time

import pytest
from benchmarks.slow_instance import main, run_throttled

BUSY = [sys.executable, "-c", "import time\nend = time.time() + 1.5\nwhile time.time() < end: pass"]


def _child_cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def test_a_busy_command_gets_about_its_share_of_the_cpu() -> None:
    before, start = _child_cpu_seconds(), time.monotonic()
    assert run_throttled(BUSY, share=0.25, period=0.1) == 0
    cpu, wall = _child_cpu_seconds() - before, time.monotonic() - start
    # Unthrottled, a busy loop's CPU time is its wall time; stopped 75 % of each cycle it is ~a quarter.
    assert cpu < 0.5 * wall, (cpu, wall)


def test_the_exit_status_passes_through() -> None:
    assert main(["--share", "1", "--", sys.executable, "-c", "raise SystemExit(3)"]) == 3


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--share", "0", "--", "true"], "--share=0.0 must be in (0, 1]"),
        (["--share", "0.5", "--period", "0", "--", "true"], "--period=0.0 must be > 0"),
        (["--share", "0.5"], "no command"),
    ],
)
def test_bad_arguments_fail_in_one_line(argv: list[str], message: str, capsys) -> None:
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2 and message in capsys.readouterr().err
