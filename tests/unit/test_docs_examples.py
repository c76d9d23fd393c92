"""Every Python block of docs/extending.md runs (in a fresh namespace each) and its asserts hold."""

from __future__ import annotations

import re
import sys
import types
from pathlib import Path

import pytest

from mrexplore import strategies
from mrexplore.sim import sensors

DOC = Path(__file__).resolve().parents[2] / "docs" / "extending.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


def test_the_page_has_examples():
    assert len(BLOCKS) >= 6


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_example_runs(index, monkeypatch):
    # examples register strategies and sensors: undo that after each
    monkeypatch.setattr(strategies, "REGISTRY", dict(strategies.REGISTRY))
    monkeypatch.setattr(sensors, "SENSORS", dict(sensors.SENSORS))
    module = types.ModuleType(f"docs_example_{index}")  # dataclasses look their module up
    monkeypatch.setitem(sys.modules, module.__name__, module)
    exec(compile(BLOCKS[index], f"{DOC.name}[{index}]", "exec"), module.__dict__)
