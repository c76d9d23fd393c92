"""The folder rule: the folder a module sits in says what it may import.

Layers, lowest first (``mrexplore/__init__`` is the package's facade and is not checked):

    0  leaves       errors params grid config imaging _kernels _rollout _rrt_filter _rrt _baselines
    1  world (TRUTH)   robot (BELIEF)
    2  strategies (BELIEF)   evaluation
    3  sim (TRUTH)
    4  io
    5  experiments
    6  analysis
    7  cli   env (the RL environments: a top layer that nothing imports)

A module imports only modules of its own package or of a lower layer, never a higher one, even
inside a function; belief packages never import truth packages; and there are no import cycles
between modules. A new module is covered by its folder, without editing a list here.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "mrexplore"
LAYERS = {
    "errors": 0, "params": 0, "grid": 0, "config": 0, "imaging": 0, "_kernels": 0, "_rollout": 0,
    "_rrt_filter": 0,
    "_rrt": 0,
    "_baselines": 0,
    "world": 1, "robot": 1,
    "strategies": 2, "evaluation": 2,
    "sim": 3, "io": 4, "experiments": 5, "analysis": 6, "cli": 7, "env": 7,
}
TRUTH = {"world", "sim"}
BELIEF = {"robot", "strategies"}


def module_name(path: Path, root: Path = PACKAGE) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    return {module_name(p, root): p for p in sorted(root.rglob("*.py"))}


def unit(name: str) -> str | None:
    """The first part below the package (``mrexplore.sim.loop`` -> ``sim``), or None."""
    parts = name.split(".")
    return parts[1] if len(parts) > 1 and parts[0] == "mrexplore" else None


def imports(path: Path, known: set[str]) -> set[str]:
    """Package modules imported by ``path``, anywhere in it (functions and TYPE_CHECKING too)."""
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            for alias in node.names:  # a module imported from its package, else the package
                sub = f"{node.module}.{alias.name}"
                names.add(sub if sub in known else node.module)
    return {n for n in names if n in known}


def violations(root: Path = PACKAGE) -> list[str]:
    found = modules(root)
    known = set(found)
    bad = []
    for name, path in found.items():
        here = unit(name)
        if here is None:  # the package facade
            continue
        assert here in LAYERS, f"{name}: folder '{here}' has no layer in this test's LAYERS"
        for target in sorted(imports(path, known)):
            there = unit(target)
            if there is None or there == here:
                continue
            if LAYERS[there] > LAYERS[here] or (LAYERS[there] == LAYERS[here] and LAYERS[here]):
                bad.append(f"{name} imports {target} ({here} may not import {there})")
            elif here in BELIEF and there in TRUTH:
                bad.append(f"{name} imports {target} (belief must not read the truth)")
    return bad


def cycles(root: Path = PACKAGE) -> list[list[str]]:
    """Import cycles between modules (a package's ``__init__`` re-exporting its own modules is
    no cycle when those modules do not import the package back). The root facade is left out:
    it imports nothing when imported (``mrexplore.run`` is looked up on first use)."""
    found = modules(root)
    found.pop(root.name)
    known = set(found)
    graph = {name: {t for t in imports(path, known) if t != name} for name, path in found.items()}
    loops, state = [], {}

    def visit(node: str, stack: list[str]) -> None:
        state[node] = "open"
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                loops.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return loops


def test_no_module_imports_a_higher_layer_and_belief_never_reads_the_truth():
    assert violations() == []


def test_no_import_cycles():
    assert cycles() == []


def fake_package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "mrexplore"
    for relative, text in {"__init__.py": "", **files}.items():
        path = root / relative
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


@pytest.mark.parametrize(("files", "needle"), [
    ({"robot/__init__.py": "", "robot/plan.py": "def f():\n    from mrexplore.sim import loop\n",
      "sim/__init__.py": "", "sim/loop.py": ""}, "robot may not import sim"),
    ({"strategies/__init__.py": "", "strategies/x.py": "import mrexplore.world.starts\n",
      "world/__init__.py": "", "world/starts.py": ""}, "belief must not read the truth"),
    ({"grid.py": "from mrexplore.io import atomic\n", "io/__init__.py": "",
      "io/atomic.py": ""}, "grid may not import io"),
])
def test_the_rule_sees_a_violation_in_a_new_module(tmp_path, files, needle):
    root = fake_package(tmp_path, files)
    assert any(needle in v for v in violations(root)), violations(root)


def test_the_cycle_check_sees_a_cycle(tmp_path):
    root = fake_package(tmp_path, {"sim/__init__.py": "", "sim/a.py": "from mrexplore.sim import b\n",
                                   "sim/b.py": "from mrexplore.sim.a import x\n"})
    assert cycles(root) == [["mrexplore.sim.a", "mrexplore.sim.b", "mrexplore.sim.a"]]
