"""Real runs in one process and in two worker processes give the same metrics, every one."""

from __future__ import annotations

import json

import pytest

from mrexplore.evaluation.record import MACHINE_DEPENDENT
from mrexplore.experiments import ExperimentPlan, run_batch


@pytest.mark.slow
def test_real_runs_serial_and_in_two_processes_agree_in_every_metric(tmp_path):
    plan = ExperimentPlan(worlds=("warehouse", "office"), starts=("near",),
                          strategies=("nearest", "cfe", "rrt"), robots=(3,), runs=2, seed=11,
                          settings={"sim.max_time": 40})
    run_batch(plan, tmp_path / "serial", workers=1)
    run_batch(plan, tmp_path / "parallel", workers=2)
    for spec in plan.expand():
        one = json.loads((tmp_path / "serial" / spec.folder / "metrics.json").read_text())
        two = json.loads((tmp_path / "parallel" / spec.folder / "metrics.json").read_text())
        assert one["stop_reason"] != "error", one["error"]
        for key in MACHINE_DEPENDENT:
            one.pop(key), two.pop(key)
        assert one == two, spec.folder
