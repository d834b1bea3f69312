"""Write a dataset directory atomically: a reader of `root` sees the old dataset, nothing, or the new one."""

import shutil
import signal
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from lerobot_ghcbc.datasets.check import INFO_FILE

INCOMPLETE_MARK = ".incomplete-"
# What a LeRobotDataset directory holds (v3.0: written by LeRobot, or by a Hub download), by top-level
# entry: the file suffixes allowed below it (None: anything). `--overwrite` replaces nothing else.
DATASET_ENTRIES: dict[str, tuple[str, ...] | None] = {
    "meta": (".json", ".jsonl", ".parquet"),
    "data": (".parquet",),
    "videos": (".mp4",),
    "images": (".png", ".jpg", ".jpeg"),
    ".cache": None,  # huggingface_hub's local-dir download metadata
    "README.md": (),
    ".gitattributes": (),
}
MAX_LISTED = 3


class DatasetExistsError(FileExistsError):
    """The output root already exists and may not be replaced (no `overwrite`, or not a dataset)."""


def foreign_entries(root: Path) -> list[str]:
    """Paths under the directory `root` that a LeRobotDataset does not write ([] for a pure dataset)."""
    found = []
    for entry in sorted(root.iterdir()):
        suffixes = DATASET_ENTRIES.get(entry.name, ())
        if entry.name not in DATASET_ENTRIES or entry.is_symlink():
            found.append(entry.name)
        elif suffixes == ():  # a file such as README.md
            if not entry.is_file():
                found.append(entry.name)
        elif not entry.is_dir():
            found.append(entry.name)
        elif suffixes is not None:
            found += [
                str(path.relative_to(root))
                for path in sorted(entry.rglob("*"))
                if path.is_symlink() or (path.is_file() and path.suffix.lower() not in suffixes)
            ]
    return found


def check_output_root(root: Path, overwrite: bool, flag: str = "--root") -> Path:
    """Absolute `root`; refused if it exists, unless `overwrite` and it is a LeRobotDataset and nothing else.

    `flag` is the command-line argument that gave `root`, named in the messages.
    """
    root = Path(root).expanduser().absolute()
    if not root.exists() and not root.is_symlink():
        return root
    if not overwrite:
        raise DatasetExistsError(
            f"{flag} {root} already exists. Pass --overwrite to replace it (the old dataset is "
            f"only removed once the new one is complete), or choose another {flag}."
        )
    if root.is_symlink() or not root.is_dir():
        raise DatasetExistsError(
            f"--overwrite refused: {flag} {root} is not a dataset directory but a "
            f"{'symlink' if root.is_symlink() else 'file'}; expected a LeRobotDataset directory or a new path."
        )
    if not any(root.iterdir()):
        return root  # an empty directory: nothing to lose
    if not (root / INFO_FILE).is_file():
        contents = sorted(p.name for p in root.iterdir())
        raise DatasetExistsError(
            f"--overwrite refused: {flag} {root} is not a LeRobotDataset (no {INFO_FILE}; it holds "
            f"{_listing(contents) or 'nothing'}); expected a dataset directory or a new path, so nothing was deleted."
        )
    foreign = foreign_entries(root)
    if foreign:
        raise DatasetExistsError(
            f"--overwrite refused: {flag} {root} is a dataset but also holds {_listing(foreign)}, which a "
            "LeRobotDataset does not write; expected only meta/, data/, videos/, images/. Move them "
            "away or choose another path; nothing was deleted."
        )
    return root


def _listing(names: list[str]) -> str:
    shown = ", ".join(names[:MAX_LISTED])
    return shown + (f" and {len(names) - MAX_LISTED} more" if len(names) > MAX_LISTED else "")


@contextmanager
def atomic_output_dir(root: Path, overwrite: bool, flag: str = "--root") -> Iterator[Path]:
    """Yield a not-yet-existing path to write into; it is renamed to `root` only if the block succeeds.

    The staging dir is a hidden sibling of `root` (same filesystem, so `rename` is atomic). On any
    exception, Ctrl-C or SIGTERM it is removed; after SIGKILL a `.<name>.incomplete-*` sibling may be
    left behind, but never a dataset at `root`. With `overwrite` the old dataset is moved aside and
    deleted only after the new one is in place.
    """
    root = check_output_root(root, overwrite, flag)
    root.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{root.name}{INCOMPLETE_MARK}", dir=root.parent))
    try:
        target = staging / root.name
        yield target
        if not target.is_dir():
            raise RuntimeError(f"Nothing was written to {target}")
        if root.exists():
            check_output_root(root, overwrite, flag)  # again: the directory may have changed meanwhile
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


@contextmanager
def no_per_episode_bars() -> Iterator[None]:
    """Hide the Hugging Face `datasets` bars ("Map", "Saving") drawn for every saved episode, so a
    recording shows one progress bar for the whole job."""
    import datasets

    was_enabled = datasets.is_progress_bar_enabled()
    datasets.disable_progress_bars()
    try:
        yield
    finally:
        if was_enabled:
            datasets.enable_progress_bars()
