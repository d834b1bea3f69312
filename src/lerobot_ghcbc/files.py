"""Result files written whole or not at all."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows: no advisory locks; runs side by side there may drop each other's entries
    fcntl = None  # type: ignore[assignment]


def write_atomic(path: Path, text: str) -> None:
    """Write via a temporary sibling, so an interrupted run never leaves a truncated results file
    (and a results file of several entries never loses the others)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


@contextmanager
def locked(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``path`` (through ``.<name>.lock`` beside it) for a read-modify-write:
    runs side by side that share a results file (e.g. two robustness suites) then each keep the
    other's entries instead of writing back the state they read at start."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(f".{path.name}.lock"), "w") as lock:
        if fcntl is not None:
            fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes
        yield
