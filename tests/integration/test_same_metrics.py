"""Speed work must not change results: short runs of each shipped strategy, every metric compared
with values stored from the code as it was (``same_metrics_reference.json`` beside this file).
The stored values were made with the code before the speed work, under the run model of the time
it was merged (with the timing variation of ``timing.*``): the speed work changed none of them.

A deliberate change of the run model (a new default, a fixed bug) changes these values too. Then
regenerate them, check the difference is the intended one, and commit the new file with the change::

    PYTHONPATH=src python tests/integration/test_same_metrics.py --regenerate

The full check over the 24 reference runs is ``benchmarks/same_metrics.py``; this test is its fast
guard (a few simulated seconds per strategy, on near and far starts, with the local planner).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from mrexplore.config import Scenario
from mrexplore.experiments.settings import apply_settings
from mrexplore.sim.loop import Simulation

REFERENCE = Path(__file__).with_name("same_metrics_reference.json")
# (world, start, strategy, simulated seconds, robots): each strategy, near and far, several
# worlds, and a team the worlds have no start table for (placed starts)
CASES = [
    ("office", "near", "cfe", 25.0, 3),
    ("maze", "far", "cfe", 15.0, 3),
    ("warehouse", "near", "rrt", 25.0, 3),
    ("blocks", "far", "nearest", 25.0, 3),
    ("office", "far", "nearest", 10.0, 6),
]
# what the machine decides, not the model (and the parameter echo, which grows with new keys)
MACHINE = ("wall_time_s", "real_time_factor", "version", "scenario")


def case_id(case: tuple[str, str, str, float, int]) -> str:
    return "_".join(str(part) for part in case)


def metrics_of(case: tuple[str, str, str, float, int]) -> dict:
    world, start, strategy, seconds, robots = case
    scenario = apply_settings(Scenario(world=world, start=start, strategy=strategy, seed=1),
                              {"sim.max_time": seconds, "robots": robots})
    metrics = Simulation(scenario).run().metrics
    # through JSON, as metrics.json holds them (tuples become lists)
    return json.loads(json.dumps({k: v for k, v in metrics.items() if k not in MACHINE}))


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_metrics_equal_the_stored_reference(case):
    stored = json.loads(REFERENCE.read_text())
    assert case_id(case) in stored, "no stored values for this case: regenerate (see the module doc)"
    expected, got = stored[case_id(case)], metrics_of(case)
    differ = sorted(k for k in set(expected) | set(got) if expected.get(k) != got.get(k))
    assert not differ, f"metrics changed: {differ} (an intended model change? regenerate, see the doc)"


def main() -> None:
    if sys.argv[1:] != ["--regenerate"]:
        sys.exit("usage: python tests/integration/test_same_metrics.py --regenerate")
    REFERENCE.write_text(json.dumps({case_id(c): metrics_of(c) for c in CASES}, indent=1, sort_keys=True)
                         + "\n")
    print(f"wrote {REFERENCE}")


if __name__ == "__main__":
    main()
