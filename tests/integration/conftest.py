"""Fixtures shared by the integration tests: the foreign-layout datasets (built once per session) and
the project's console scripts run as a user runs them."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.integration.layouts import LAYOUTS, make_dataset

BIN = Path(sys.executable).parent
ENV = {
    **os.environ,
    "MUJOCO_GL": "egl",
    "HF_HUB_OFFLINE": "1",
    "WANDB_MODE": "disabled",
    "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS", "1"),
}


def run_cli(
    name: str, *args: str, check: bool = True, timeout: int = 600, **kw
) -> subprocess.CompletedProcess:
    """Run a console script of this venv (`lerobot-train`, `lerobot-ghcbc-annotate`, ...)."""
    proc = subprocess.run(
        [str(BIN / name), *args], capture_output=True, text=True, env={**ENV, **kw.pop("env", {})},
        timeout=timeout, **kw,
    )  # fmt: skip
    if check:
        assert proc.returncode == 0, (
            f"{name} failed ({proc.returncode}):\n{proc.stdout[-4000:]}\n{proc.stderr[-6000:]}"
        )
    return proc


def last_line(proc: subprocess.CompletedProcess) -> str:
    lines = [line for line in proc.stderr.strip().splitlines() if line.strip()]
    return lines[-1] if lines else ""


@pytest.fixture(scope="session")
def foreign_datasets(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """layout name -> root of its synthetic dataset (3 episodes x 40 frames, video)."""
    base = tmp_path_factory.mktemp("foreign")
    roots = {}
    for name, layout in LAYOUTS.items():
        roots[name] = base / name
        make_dataset(layout, roots[name])
    return roots
