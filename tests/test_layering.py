"""Import layering: the Sawyer world, the experts and the datasets never import the policy; the
gripper toggle rule is one module shared by the datasets and the policy."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "lerobot_ghcbc"
NEUTRAL = ("constants.py", "world.py", "quaternion.py", "segments.py")


def _imports(path: Path) -> set[str]:
    """Every module `path` imports, at top level or inside functions."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


@pytest.mark.parametrize(
    ("files", "forbidden"),
    [
        ("envs", ("lerobot_ghcbc.policy", "lerobot_ghcbc.datasets")),
        ("experts", ("lerobot_ghcbc.policy", "lerobot_ghcbc.datasets")),
        ("datasets", ("lerobot_ghcbc.policy",)),
        ("neutral", ("lerobot_ghcbc.policy", "lerobot_ghcbc.datasets", "lerobot_ghcbc.envs")),
    ],
)
def test_lower_layers_do_not_import_upper_ones(files: str, forbidden: tuple[str, ...]) -> None:
    paths = [SRC / name for name in NEUTRAL] if files == "neutral" else sorted((SRC / files).rglob("*.py"))
    offenders = [
        f"{path.relative_to(SRC)} imports {name}"
        for path in paths
        for name in sorted(_imports(path))
        if name.startswith(forbidden)
    ]
    assert not offenders


def test_importing_the_env_does_not_import_the_policy() -> None:
    code = (
        "import importlib.util, sys\n"
        "import lerobot_ghcbc, lerobot_ghcbc.envs, lerobot_ghcbc.experts, lerobot_ghcbc.datasets.features\n"
        "if importlib.util.find_spec('mujoco'):\n"
        "    import lerobot_ghcbc.envs.sawyer_env\n"
        "loaded = sorted(m for m in sys.modules if m.startswith('lerobot_ghcbc.policy'))\n"
        "assert not loaded, loaded\n"
        "from lerobot.envs.configs import EnvConfig\n"
        "assert 'ghcbc_sawyer' in EnvConfig.get_known_choices()\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=300)


def test_datasets_and_policy_share_one_toggle_rule() -> None:
    from lerobot_ghcbc import segments
    from lerobot_ghcbc.policy import gripper

    for name in gripper.__all__:
        assert getattr(gripper, name) is getattr(segments, name), name
