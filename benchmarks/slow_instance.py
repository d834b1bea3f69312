"""Run a command as if on a slower machine instance: it gets only a fraction of the CPU time.

Machine instances of the same kind differ 2-3x in speed here, and a session cannot choose its
instance. This runs a command (and every process it starts, one process group) for ``--share`` of
each ``--period`` and stops it with SIGSTOP for the rest, so CPU-bound work takes at least
1 / share times as long (``--share 0.42`` made the quickstart 3.0x slower, not 2.4x: threads that
wait for each other lose more than the stopped time). An emulation (memory and I/O are not slowed),
so report its times as such, with the slowdown it gave. Run it alone, like every timing here:

    python -m benchmarks.slow_instance --share 0.42 -- env OUT=outputs/qs_slow bash examples/quickstart.sh
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import subprocess
import sys
import time


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--share", type=float, required=True, help="fraction of CPU time the command gets, in (0, 1]"
    )
    p.add_argument(
        "--period", type=float, default=0.2, help="seconds of one run-and-stop cycle (default 0.2)"
    )
    p.add_argument("command", nargs=argparse.REMAINDER, help="the command, after --")
    return p


def _signal_group(pgid: int, sig: signal.Signals) -> None:
    with contextlib.suppress(ProcessLookupError):  # the group ended between two checks
        os.killpg(pgid, sig)


def run_throttled(command: list[str], share: float, period: float) -> int:
    """Run ``command`` at ``share`` of the CPU; its exit status."""
    proc = subprocess.Popen(command, start_new_session=True)
    pgid = proc.pid  # start_new_session: the command leads its own group
    on, off = share * period, (1 - share) * period
    try:
        while proc.poll() is None:
            time.sleep(on)
            if off > 0 and proc.poll() is None:
                _signal_group(pgid, signal.SIGSTOP)
                time.sleep(off)
                _signal_group(pgid, signal.SIGCONT)
    except KeyboardInterrupt:
        _signal_group(pgid, signal.SIGCONT)
        _signal_group(pgid, signal.SIGINT)
        return proc.wait()
    finally:
        _signal_group(pgid, signal.SIGCONT)  # never leave a stopped group behind
    return proc.returncode


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not 0 < args.share <= 1:
        parser.error(f"--share={args.share} must be in (0, 1], e.g. --share 0.5 for about half the CPU")
    if args.period <= 0:
        parser.error(f"--period={args.period} must be > 0 seconds, e.g. --period 0.2")
    if not command:
        parser.error("no command: put it after --, e.g. -- bash examples/quickstart.sh")
    start = time.monotonic()
    status = run_throttled(command, args.share, args.period)
    print(
        f"[slow_instance] share {args.share}: {time.monotonic() - start:.0f} s wall, exit {status}",
        file=sys.stderr,
    )
    return status


if __name__ == "__main__":
    raise SystemExit(main())
