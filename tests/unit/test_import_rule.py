"""Only the simulator and the evaluator read the ground truth (DESIGN.md): an import rule."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "mrexplore"
TRUTH_MODULES = {"mrexplore.worlds", "mrexplore.lidar", "mrexplore.raycast",
                 "mrexplore.simulation", "mrexplore.metrics", "mrexplore.outputs"}
BELIEF_SIDE = ["mapping.py", "merge.py", "frontiers.py", "planning.py", "navigation.py",
               *sorted(p.relative_to(PACKAGE).as_posix()
                       for p in (PACKAGE / "strategies").glob("*.py")
                       if p.name != "conformance.py")]


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names.update(f"{node.module}.{alias.name}" for alias in node.names)
    return names


@pytest.mark.parametrize("relative", BELIEF_SIDE)
def test_belief_side_never_imports_the_truth(relative):
    found = imported_modules(PACKAGE / relative) & TRUTH_MODULES
    assert not found, f"{relative} imports {sorted(found)}"


def test_the_rule_sees_a_violation(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from mrexplore import worlds\nimport mrexplore.lidar\n")
    assert imported_modules(bad) & TRUTH_MODULES == {"mrexplore.worlds", "mrexplore.lidar"}
