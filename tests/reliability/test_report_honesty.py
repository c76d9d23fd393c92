"""`mrexplore report` tells the truth about a batch: runs it could not read are named and
counted, statistics that cannot be computed say why, intervals stay inside their quantity's range.

Batches are written by :func:`run_batch` with a cheap runner whose numbers are chosen so that each
case is certain (identical runs, a wide spread at n = 2); one real batch runs the simulator.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from mrexplore.cli import app
from mrexplore.experiments import ExperimentPlan, run_batch
from mrexplore.experiments.batch import collect_records
from mrexplore.io.atomic import atomic_dir, atomic_write_json
from mrexplore.io.records import read_results_csv, write_results_csv

STRATEGIES = ("nearest", "cfe")
TIME = {"nearest": 100.0, "cfe": 80.0}  # every run of a strategy takes the same time


def plan(runs: int) -> ExperimentPlan:
    return ExperimentPlan(worlds=("warehouse",), strategies=STRATEGIES, robots=(2,), runs=runs)


def same_time_runner(scenario, run_dir: Path) -> dict:
    """Identical times per strategy; team distances 10 m or 60 m by seed (a wide spread)."""
    distance = 10.0 if scenario.seed % 2 else 60.0
    metrics = {"world": scenario.world, "start": scenario.start, "strategy": scenario.strategy,
               "robots": scenario.robots, "seed": scenario.seed, "run_name": scenario.run_name,
               "stop_reason": "explored", "complete": True, "error": None,
               "exploration_time_s": TIME[scenario.strategy], "completeness": 0.96,
               "explored_area_m2": 300.0, "distance_m": [distance / 2, distance / 2],
               "total_distance_m": distance, "efficiency_m2_per_m": 300.0 / distance,
               "map_overlap": {"robot_1": 0.9, "robot_2": 0.8, "merged": 0.6},
               "sim_time_s": TIME[scenario.strategy], "scenario": scenario.to_dict()}
    with atomic_dir(run_dir, replace=True) as temp:
        (temp / "trace.csv").write_text("time_s,completeness,r1_x,r1_y,r1_yaw,r1_dist_m,"
                                        "r2_x,r2_y,r2_yaw,r2_dist_m\n0,0.1,0,0,0,0,1,0,0,0\n"
                                        "50,0.96,2,1,0,3,1,3,0,4\n")
        atomic_write_json(temp / "metrics.json", metrics)
    return metrics


def batch(tmp_path: Path, runs: int = 2) -> Path:
    out = tmp_path / "b"
    summary = run_batch(plan(runs), out, runner=same_time_runner)
    assert summary.failed == 0
    return out


def rebuild_results(out: Path) -> None:
    """results.csv as the batch writes it at its end: from the run folders it can read."""
    write_results_csv(collect_records(out, plan(2).expand()), out / "results.csv")


def report(out: Path):
    result = CliRunner().invoke(app, ["report", str(out)])
    assert result.exit_code == 0, result.output
    return result.output, (out / "report" / "report.md").read_text()


def table1_row(text: str, label: str) -> str:
    return next(line for line in text.splitlines() if line.startswith(f"| {label} |"))


def test_identical_runs_get_no_p_value_and_no_negative_interval(tmp_path):
    out = batch(tmp_path)
    output, text = report(out)
    assert "4 runs (0 incomplete, 0 corrupt, 0 missing)" in output
    time_row = table1_row(text, "Exploration time (s)")
    # % diff is defined; p Welch and p paired are not (both samples constant), and never "0"
    assert "| -20.0 |" in time_row  # cfe's 80 s against nearest's 100 s (baseline: the first)
    assert "n/a (no variance); n 2/2" in time_row and "n/a (no variance); pairs 2" in time_row
    assert not re.search(r"\| 0(\.0+)?; ", time_row)
    # team distance 10 m / 60 m: the t-interval at n = 2 reaches -285 m; shown clipped, marked
    distance = next(line for line in text.splitlines()
                    if "| total_distance_m |" in line and "| nearest |" in line)
    assert "[0*, " in distance
    assert "\\* interval clipped at 0: the quantity cannot be negative" in text
    assert "n/a (no variance)" in next(line for line in text.splitlines()
                                       if "| exploration_time_s |" in line)
    rows = read_results_csv(out / "report" / "summary.csv")
    unclipped = next(r for r in rows if r["strategy"] == "nearest"
                     and r["metric"] == "total_distance_m")
    assert unclipped["ci_low"] < -200 and unclipped["ci_clipped"] is True
    assert not any(r["ci_low"] is not None and r["ci_low"] < 0 and not r["ci_clipped"]
                   for r in rows if r["metric"] in ("total_distance_m", "exploration_time_s"))


def test_a_corrupt_metrics_json_is_named_and_counted(tmp_path):
    out = batch(tmp_path)
    broken = "runs/n2/warehouse_near_nearest_2"
    (out / broken / "metrics.json").write_text('{"stop_reason": "expl')  # cut off mid-write
    rebuild_results(out)
    output, text = report(out)
    assert "4 runs (0 incomplete, 1 corrupt, 0 missing)" in output
    assert f"left out: {broken} (corrupt: metrics.json is not valid JSON" in output
    left_out = text.split("## Runs left out", 1)[1].split("## Table 1", 1)[0]
    assert f"`{broken}` | nearest | warehouse | 2 | corrupt: metrics.json is not valid JSON" \
        in left_out
    assert "1 of 4 runs of the plan have no usable metrics.json (1 corrupt, 0 missing)" in left_out
    # the baseline nearest keeps one run: the tests say so instead of showing numbers
    assert "n/a (n < 2); n 2/1" in table1_row(text, "Exploration time (s)")
    assert "1 left out" in text.split("## Table 2", 1)[1]


def test_a_missing_run_is_named_and_counted(tmp_path):
    out = batch(tmp_path)
    gone = "runs/n2/warehouse_near_cfe_1"
    shutil.rmtree(out / gone)
    rebuild_results(out)
    output, text = report(out)
    assert "4 runs (0 incomplete, 0 corrupt, 1 missing)" in output
    assert f"left out: {gone} (missing: no run folder" in output
    assert f"`{gone}` | cfe | warehouse | 1 | missing: no run folder" in text
    # a run folder without metrics.json, and no results.csv at all: still accounted for
    (out / "results.csv").unlink()
    (out / gone).mkdir(parents=True)
    output, text = report(out)
    assert "4 runs (0 incomplete, 0 corrupt, 1 missing)" in output
    assert f"`{gone}` | cfe | warehouse | 1 | missing: the run folder has no metrics.json" in text


def test_single_runs_show_why_there_are_no_statistics(tmp_path):
    out = batch(tmp_path, runs=1)
    output, text = report(out)
    assert "2 runs (0 incomplete, 0 corrupt, 0 missing)" in output
    time_row = table1_row(text, "Exploration time (s)")
    assert "n/a (n < 2); n 1/1" in time_row and "n/a (n < 2); pairs 1" in time_row
    summary_rows = [line for line in text.splitlines() if "| exploration_time_s |" in line]
    assert summary_rows and all(line.endswith("| 1 | 100 | n/a (n < 2) | n/a (n < 2) |")
                                or line.endswith("| 1 | 80 | n/a (n < 2) | n/a (n < 2) |")
                                for line in summary_rows)
    assert "None: every run of the plan has a readable metrics.json." in text
    assert not re.search(r"\bnan\b", text, re.IGNORECASE)


@pytest.mark.slow
def test_a_real_batch_of_single_runs_reports_n_a(tmp_path):
    out = tmp_path / "real"
    cli = [sys.executable, "-m", "mrexplore.cli"]
    made = subprocess.run([*cli, "batch", "--worlds", "warehouse", "--strategies", "nearest,cfe",
                           "--runs", "1", "--robots", "2", "--set", "sim.max_time=10",
                           "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert made.returncode == 0, made.stderr
    shown = subprocess.run([*cli, "report", str(out)], capture_output=True, text=True,
                           timeout=300)
    assert shown.returncode == 0, shown.stderr
    assert re.search(r"^2 runs \(\d incomplete, 0 corrupt, 0 missing\)", shown.stdout)
    text = (out / "report" / "report.md").read_text()
    assert "n/a (n < 2)" in text and "## Runs left out" in text
