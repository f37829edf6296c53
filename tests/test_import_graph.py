"""The import graph of ``src/raildamp`` has no cycle and keeps the layers of
``pyproject.toml`` (import-linter), function-level imports included.

A registry (models, dampers, sensors) holds no import of the modules that register into it:
the package's ``__init__`` imports them, so that the base module is below the concrete ones.
A package's ``__init__`` importing its own submodules is not a cycle, nor is a submodule's
import of its own package.
"""

from __future__ import annotations

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted((SRC / "raildamp").rglob("*.py")):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _targets(module: str, path: Path, node, modules: dict[str, Path]) -> set[str]:
    """The raildamp modules one import statement reaches (the longest known prefix)."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    else:
        base = node.module or ""
        if node.level:
            anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
            base = ".".join(anchor + ([base] if base else []))
        names = [base] + [f"{base}.{a.name}" for a in node.names]
    found = set()
    for name in names:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        if name.startswith("raildamp") and name != module:
            found.add(name)
    return found


def import_graph() -> dict[str, set[str]]:
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in modules.items():
        is_package = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _targets(module, path, node, modules):
                    if is_package and target.rpartition(".")[0] == module:
                        continue  # a package importing its own submodule
                    if module.startswith(target + "."):
                        continue  # a submodule importing its own package
                    graph[module].add(target)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (iterative Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    counter = 0
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_the_cycle_finder_finds_a_cycle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert cycles(graph) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_package_has_no_import_cycle():
    graph = import_graph()
    assert "raildamp.models.base" in graph and "raildamp.dampers.base" in graph
    assert "raildamp.signals" in graph["raildamp.dampers.base"]  # edges are seen
    found = cycles(graph)
    assert found == [], "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_a_registry_imports_none_of_its_members():
    graph = import_graph()
    for package, members in (("models", ("quarter_lateral", "full_lateral", "wheelset")),
                             ("dampers", ("ideal", "lag", "bingham", "bouc_wen")),
                             ("sensors", ("perfect", "typical"))):
        reached = graph[f"raildamp.{package}.base"]
        assert not {f"raildamp.{package}.{m}" for m in members} & reached, package


def test_dampers_and_sensors_take_the_shared_vocabulary_from_below_the_models():
    """``Signal`` lives in ``raildamp.signals``: a damper or a sensor chain imports nothing
    of the models for it (it came from ``models/base.py``, a back-arrow)."""
    graph = import_graph()
    for module, targets in graph.items():
        if module.startswith(("raildamp.dampers", "raildamp.sensors")):
            assert not {t for t in targets if t.startswith("raildamp.models")}, module


def _lint_imports(src: Path) -> subprocess.CompletedProcess:
    """``lint-imports`` (import-linter) on the package under ``src`` with the contracts of
    ``pyproject.toml``."""
    root = SRC.parent
    command = Path(sys.executable).parent / "lint-imports"
    env = dict(os.environ, PYTHONPATH=str(src))
    return subprocess.run([str(command), "--config", str(root / "pyproject.toml"),
                           "--no-cache"], cwd=root, env=env, capture_output=True, text=True,
                          timeout=300)


def test_the_layers_of_pyproject_hold():
    """No module imports from a layer above its own (docs/architecture.md, "Layers")."""
    done = _lint_imports(SRC)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    assert "1 kept, 0 broken" in done.stdout


def test_a_back_arrow_breaks_the_layers(tmp_path):
    """The contract sees a function-level import against the layer order."""
    copy = tmp_path / "src"
    shutil.copytree(SRC / "raildamp", copy / "raildamp",
                    ignore=shutil.ignore_patterns("__pycache__"))
    sets = copy / "raildamp" / "parameters" / "sets.py"
    sets.write_text(sets.read_text(encoding="utf-8") + "\n\ndef _back():\n"
                    "    from ..studies import sweep  # noqa: F401\n", encoding="utf-8")
    done = _lint_imports(copy)
    assert done.returncode != 0
    assert "raildamp.parameters is not allowed to import raildamp.studies" in done.stdout
