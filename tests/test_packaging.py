"""The package as users install it: a built wheel carries the MJCF world, and the policy part
works without the simulator extra (mujoco / mink absent)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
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


def test_plugin_registers_without_simulator() -> None:
    out = _run(
        BLOCK_SIM
        + """
from lerobot.utils.import_utils import register_third_party_plugins
register_third_party_plugins()
from lerobot.configs.policies import PreTrainedConfig
from lerobot.envs.configs import EnvConfig
from lerobot.policies.factory import get_policy_class
assert "ghcbc" in PreTrainedConfig.get_known_choices(), PreTrainedConfig.get_known_choices()
assert "ghcbc_sawyer" in EnvConfig.get_known_choices()
cls = get_policy_class("ghcbc")
import gymnasium as gym
assert "lerobot_ghcbc/sort-v0" in gym.registry
assert "mujoco" not in sys.modules and "mink" not in sys.modules
print(cls.__name__)
"""
    )
    assert out.strip().endswith("GHCBCPolicy")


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
