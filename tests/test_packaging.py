"""The package as users install it: LeRobot's discovery registers the policy, the env config and the
gym ids without the simulator extra (mujoco / mink absent); a built wheel carries the MJCF world
and the licence files."""

from __future__ import annotations

import fnmatch
import os
import subprocess
import sys
import textwrap
import tomllib
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _run(code: str, env: dict[str, str] | None = None, cwd: Path | None = None) -> str:
    proc = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        env={**os.environ, **(env or {})},
        cwd=cwd,
        timeout=300,
    )
    assert proc.returncode == 0, f"stdout:\n{proc.stdout}\nstderr:\n{proc.stderr}"
    return proc.stdout


# Make `import mujoco` / `import mink` fail as they would without the [sim] extra.
BLOCK_SIM = """
import importlib.abc, sys
class _NoSim(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {"mujoco", "mink"}:
            raise ImportError(f"{name} blocked: simulating an install without the [sim] extra")
        return None
sys.meta_path.insert(0, _NoSim())
"""


@pytest.mark.slow
def test_plugin_registers_without_simulator() -> None:
    """The one registration test: a fresh interpreter, as the CLIs start, with the [sim] extra absent."""
    out = _run(
        BLOCK_SIM
        + """
from lerobot.utils.import_utils import register_third_party_plugins
register_third_party_plugins()
from lerobot.configs.policies import PreTrainedConfig
from lerobot.envs.configs import EnvConfig
from lerobot.policies.factory import get_policy_class, make_pre_post_processors
assert "ghcbc" in PreTrainedConfig.get_known_choices(), PreTrainedConfig.get_known_choices()
assert "ghcbc_sawyer" in EnvConfig.get_known_choices()
cls = get_policy_class("ghcbc")
pre, post = make_pre_post_processors(PreTrainedConfig.get_choice_class("ghcbc")())
steps = [type(step).__name__ for step in pre.steps]
assert "ReferencePoseNormalizerStep" not in steps, steps  # LeRobot's own steps only
from lerobot.processor import ProcessorStepRegistry
assert "ghcbc_reference_normalizer" in ProcessorStepRegistry.list()  # old checkpoints' pipelines load
import gymnasium as gym
assert all(f"lerobot_ghcbc/{task}-v0" in gym.registry for task in ("sort", "push_button", "basketball"))
assert "mujoco" not in sys.modules and "mink" not in sys.modules
print(cls.__name__)
"""
    )
    assert out.strip().endswith("GHCBCPolicy")


def test_package_data_globs_match_files() -> None:
    """Every package-data pattern ships something: a pattern that matches nothing hides a missing file."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    for package, patterns in config["package-data"].items():
        folder = REPO / config["package-dir"][package]
        names = [p.name for p in folder.iterdir() if p.is_file()]
        for pattern in patterns:
            assert fnmatch.filter(names, pattern), f"{package}: {pattern!r} matches nothing in {folder}"


@pytest.mark.slow
def test_lerobot_train_help_lists_ghcbc() -> None:
    exe = Path(sys.executable).with_name("lerobot-train")
    proc = subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "ghcbc" in proc.stdout


@pytest.mark.slow
def test_wheel_ships_mjcf_and_works_non_editable(tmp_path: Path) -> None:
    wheel_dir = tmp_path / "wheel"
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheel_dir), str(REPO)],
        check=True,
        timeout=300,
    )
    (wheel,) = wheel_dir.glob("lerobot_policy_ghcbc-*.whl")
    with zipfile.ZipFile(wheel) as archive:
        licence_files = {Path(n).name for n in archive.namelist() if ".dist-info/licenses/" in n}
    assert {"LICENSE", "NOTICE"} <= licence_files, licence_files
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(wheel)],
        check=True,
        timeout=300,
    )
    # PYTHONPATH precedes the editable finder, so this imports the installed copy, run from
    # outside the repo so that no source tree is on the path.
    out = _run(
        """
        import importlib.resources as res, lerobot_ghcbc
        root = res.files("lerobot_ghcbc.sawyer_mjcf")
        names = sorted(p.name for p in root.iterdir())
        print(lerobot_ghcbc.__file__)
        print(names)
        """,
        env={"PYTHONPATH": str(target)},
        cwd=tmp_path,
    )
    first, names = out.strip().splitlines()
    assert first.startswith(str(target))
    for required in ("sawyer.xml", "scene.xml", "sort.xml", "push_button.xml", "basketball.xml"):
        assert required in names
