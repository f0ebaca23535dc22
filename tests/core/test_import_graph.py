"""meshcore's modules import one another without cycles, and each imports on its own.

The graph is read from the sources (every import statement, at the top of a module or inside a
function: a cycle closed by a deferred import is still two modules that cannot be understood
one without the other), so the test needs no import order to find one.
"""

from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE_DIR = Path(__file__).resolve().parents[2] / "meshcore"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE_DIR.parent).with_suffix("").parts
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _modules() -> dict[str, Path]:
    return {_module_name(path): path for path in sorted(PACKAGE_DIR.rglob("*.py"))}


def _resolve(importer: str, is_package: bool, level: int, name: str | None) -> str:
    """The absolute name of ``from <level dots><name>`` in ``importer``."""
    base = importer.split(".")
    if not is_package:
        base = base[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join([*base, *([name] if name else [])])


def import_graph() -> dict[str, set[str]]:
    """meshcore module -> the meshcore modules it imports (anywhere in its source)."""
    modules = _modules()
    graph = {}
    for importer, path in modules.items():
        is_package = path.name == "__init__.py"
        found = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                found |= {alias.name for alias in node.names}
            elif isinstance(node, ast.ImportFrom):
                if node.level == 0:
                    target = node.module or ""
                else:
                    target = _resolve(importer, is_package, node.level, node.module)
                found.add(target)
                # ``from . import lepp``: the submodule itself.
                found |= {f"{target}.{alias.name}" for alias in node.names
                          if f"{target}.{alias.name}" in modules}
        graph[importer] = {name for name in found if name in modules and name != importer}
    return graph


def _cycle(graph) -> list[str] | None:
    """One import cycle (its modules, the first repeated at the end), or None."""
    state: dict[str, int] = {}   # 1: on the current path, 2: done
    path: list[str] = []

    def visit(module):
        state[module] = 1
        path.append(module)
        for target in sorted(graph[module]):
            # A package's own __init__ runs before any of its submodules: importing a
            # submodule is no edge back to it.
            if module.startswith(target + "."):
                continue
            if state.get(target) == 1:
                return [*path[path.index(target):], target]
            if target not in state:
                found = visit(target)
                if found:
                    return found
        path.pop()
        state[module] = 2
        return None

    for module in sorted(graph):
        if module not in state:
            found = visit(module)
            if found:
                return found
    return None


def test_the_graph_sees_imports():
    graph = import_graph()
    # A relative import, a deferred one inside a function, and ``from . import name``.
    assert "meshcore.errors" in graph["meshcore.options"]
    assert "meshcore.refine" in graph["meshcore.api"]
    assert "meshcore.refinement.loop" in graph["meshcore.refine"]
    assert "meshcore.io.names" in graph["meshcore.cli"]


def test_a_cycle_would_be_found():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set(), "c": {"a"}}) is None


def test_no_import_cycles():
    cycle = _cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


@pytest.mark.parametrize("module", sorted(name for name in _modules()
                                          if name not in ("meshcore.__main__",)))
def test_each_module_imports_alone(module):
    """Importing the module first, in a fresh interpreter, works (no hidden order)."""
    if module.startswith("meshcore._aot"):
        pytest.skip("built, not a source module")
    code = f"import importlib; importlib.import_module({module!r})"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=_env(), timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]


def _env():
    import os

    env = dict(os.environ)
    env["PYTHONPATH"] = str(PACKAGE_DIR.parent) + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("QT_QPA_PLATFORM", "offscreen")
    return env


def test_importlib_finds_every_module():
    for module in _modules():
        if module != "meshcore.__main__":
            assert importlib.util.find_spec(module) is not None
