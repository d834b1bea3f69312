"""Write a dataset directory atomically: a reader of `root` sees the old dataset, nothing, or the new one."""

import shutil
import signal
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

INCOMPLETE_MARK = ".incomplete-"


class DatasetExistsError(FileExistsError):
    """The output root already exists and `overwrite` was not requested."""


def check_output_root(root: Path, overwrite: bool) -> Path:
    """Absolute `root`, refused if it exists and `overwrite` is false."""
    root = Path(root).expanduser().absolute()
    if root.exists() and not overwrite:
        raise DatasetExistsError(
            f"Output root {root} already exists. Pass --overwrite to replace it (the old dataset is "
            "only removed once the new one is complete), or choose another --root."
        )
    if root.exists() and not root.is_dir():
        raise DatasetExistsError(f"Output root {root} exists and is not a directory.")
    return root


@contextmanager
def atomic_output_dir(root: Path, overwrite: bool) -> Iterator[Path]:
    """Yield a not-yet-existing path to write into; it is renamed to `root` only if the block succeeds.

    The staging dir is a hidden sibling of `root` (same filesystem, so `rename` is atomic). On any
    exception, Ctrl-C or SIGTERM it is removed; after SIGKILL a `.<name>.incomplete-*` sibling may be
    left behind, but never a dataset at `root`. With `overwrite` the old dataset is moved aside and
    deleted only after the new one is in place.
    """
    root = check_output_root(root, overwrite)
    root.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{root.name}{INCOMPLETE_MARK}", dir=root.parent))
    try:
        target = staging / root.name
        yield target
        if not target.is_dir():
            raise RuntimeError(f"Nothing was written to {target}")
        if root.exists():
            root.rename(staging / "replaced")
        target.rename(root)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def raise_on_sigterm() -> None:
    """Turn SIGTERM (e.g. `kill`) into an exception so `atomic_output_dir` cleans up as for Ctrl-C."""

    def _handler(signum: int, _frame: object) -> None:
        raise KeyboardInterrupt(f"signal {signum}")

    signal.signal(signal.SIGTERM, _handler)


def dir_size_bytes(path: Path) -> int:
    return sum(p.stat().st_size for p in Path(path).rglob("*") if p.is_file())
