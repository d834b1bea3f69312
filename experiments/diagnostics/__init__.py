"""One-off measurements that explain a result; each is run as ``python -m experiments.diagnostics.NAME``."""

from pathlib import Path


def require_recording(root: Path) -> None:
    """Stop with one line unless ``root`` is a dataset recorded by ``lerobot-ghcbc-record`` (the
    diagnostics that replay demos need its seeds)."""
    if not (root / "meta" / "ghcbc_recording.json").is_file():
        raise SystemExit(f"--root {root}: no meta/ghcbc_recording.json; record it with lerobot-ghcbc-record.")
