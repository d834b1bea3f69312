"""Import layering, proved on the whole import graph: the Sawyer world never reaches the recorder,
the evaluation or the policy, directly or through any chain of imports; the policy never reaches
the simulator; no module of the package imports itself back through a cycle; the gripper toggle
rule is one module shared by the datasets and the policy.

The graph is read statically (every `import` statement, at module level or inside functions, since
a lazy import is still a dependency), so a chain through a module that is not installed here is
caught too. Imports inside a module-level ``__getattr__`` (PEP 562 lazy attributes) are access
paths for users, not dependencies of the module, and are left out.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "lerobot_ghcbc"
NEUTRAL = ("constants", "world", "quaternion", "segments", "errors", "device", "files")
UPPER = ("policy", "datasets", "evaluation", "envs", "experts", "presets")

# layer -> the packages (or modules) of lerobot_ghcbc it must never reach
LAYERS: dict[str, tuple[str, ...]] = {
    "envs": ("policy", "datasets", "evaluation", "experts", "presets"),
    "experts": ("policy", "datasets", "evaluation", "presets"),
    "datasets": ("policy", "evaluation", "presets"),
    "policy": ("envs", "experts", "evaluation"),
    **{name: UPPER for name in NEUTRAL},
}


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@cache
def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted((SRC / PACKAGE).rglob("*.py"))}


def _imports_of(path: Path) -> set[str]:
    """Modules of the package that `path` imports explicitly (a `from pkg import name` counts as
    the submodule when `name` is one, else as `pkg`)."""
    tree = ast.parse(path.read_text())
    lazy = {
        id(node)
        for fn in tree.body
        if isinstance(fn, ast.FunctionDef) and fn.name == "__getattr__"
        for node in ast.walk(fn)
    }
    found: set[str] = set()
    for node in ast.walk(tree):
        if id(node) in lazy:
            continue
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found |= {f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in _modules() else node.module
                      for a in node.names}  # fmt: skip
    return {name for name in found if name in _modules()}


@cache
def _graph() -> dict[str, frozenset[str]]:
    return {name: frozenset(_imports_of(path)) for name, path in _modules().items()}


def _reachable(start: str) -> dict[str, list[str]]:
    """Every module reachable from `start`, with one import chain that leads to it."""
    chains = {start: [start]}
    todo = [start]
    while todo:
        here = todo.pop()
        for nxt in sorted(_graph()[here]):
            if nxt not in chains:
                chains[nxt] = [*chains[here], nxt]
                todo.append(nxt)
    return chains


def _in(module: str, part: str) -> bool:
    prefix = f"{PACKAGE}.{part}"
    return module == prefix or module.startswith(prefix + ".")


@pytest.mark.parametrize("layer", sorted(LAYERS))
def test_a_layer_never_reaches_the_layers_above_it(layer: str) -> None:
    starts = [m for m in _modules() if _in(m, layer)]
    assert starts, f"no module {PACKAGE}.{layer}"
    offenders = sorted(
        " -> ".join(chain)
        for start in starts
        for reached, chain in _reachable(start).items()
        if any(_in(reached, part) for part in LAYERS[layer])
    )
    assert not offenders, "\n".join(offenders)


def test_the_package_has_no_import_cycles() -> None:
    cycles = sorted(
        " -> ".join([*chain, module])
        for module in _modules()
        for reached, chain in _reachable(module).items()
        if reached != module and module in _graph()[reached]
    )
    assert not cycles, "\n".join(cycles[:10])


def test_the_graph_sees_lazy_imports(tmp_path: Path) -> None:
    # The reader itself: an import inside a function is an edge; one inside __getattr__ is not.
    path = tmp_path / "probe.py"
    path.write_text(
        "def f():\n    from lerobot_ghcbc.world import TASKS\n"
        "def __getattr__(name):\n    from lerobot_ghcbc.policy import configuration_ghcbc\n"
    )
    assert _imports_of(path) == {"lerobot_ghcbc.world"}


@pytest.mark.slow
def test_importing_the_env_loads_no_upper_layer() -> None:
    # The same at run time, through the real import system and the package __init__ files.
    code = (
        "import importlib.util, sys\n"
        "import lerobot_ghcbc, lerobot_ghcbc.envs, lerobot_ghcbc.experts\n"
        "if importlib.util.find_spec('mujoco'):\n"
        "    import lerobot_ghcbc.envs.sawyer_env\n"
        "upper = ('lerobot_ghcbc.policy', 'lerobot_ghcbc.datasets', 'lerobot_ghcbc.evaluation')\n"
        "loaded = sorted(m for m in sys.modules if m.startswith(upper))\n"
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
