"""Batch plans, executors, resume, failures and results.csv, with a cheap fake runner."""

from __future__ import annotations

import dataclasses
import json
import zlib
from pathlib import Path

import numpy as np
import pytest

from mrexplore import strategies
from mrexplore.experiments import (
    ExperimentPlan,
    GridPoint,
    load_plan,
    plan_from_dict,
    run_batch,
)
from mrexplore.io.atomic import atomic_dir, atomic_write_json
from mrexplore.io.records import read_metrics, read_results_csv
from mrexplore.params import ParameterError, param

WORLDS = ("office", "warehouse")


@dataclasses.dataclass(frozen=True)
class FakeParams:
    level: int = param(1, "a parameter the tests set")


@pytest.fixture(autouse=True)
def fake_strategies(monkeypatch):
    """Two registered strategies 'alpha' and 'beta' (removed again after each test)."""
    for name in ("alpha", "beta"):
        spec = strategies.StrategySpec(name, "test", FakeParams, lambda params: None)
        monkeypatch.setitem(strategies.REGISTRY, name, spec)


def small_plan(**changes) -> ExperimentPlan:
    fields = {"worlds": WORLDS, "starts": ("near",), "strategies": ("alpha", "beta"),
              "robots": (2,), "runs": 3, "seed": 7}
    fields.update(changes)
    return ExperimentPlan(**fields)


def fake_metrics(scenario) -> dict:
    """Deterministic made-up metrics of a scenario (crc32, not hash(): stable across processes)."""
    key = [scenario.seed, zlib.crc32(scenario.world.encode()),
           zlib.crc32(scenario.strategy.encode())]
    rng = np.random.default_rng(key)
    distances = [float(d) for d in rng.uniform(5, 50, scenario.robots)]
    time_s = float(rng.uniform(50, 300))
    return {
        "world": scenario.world, "start": scenario.start, "strategy": scenario.strategy,
        "robots": scenario.robots, "seed": scenario.seed, "stop_reason": "explored",
        "complete": True, "error": None, "exploration_time_s": time_s,
        "time_to": {"0.5": time_s / 3, "0.95": time_s}, "completeness": 0.96,
        "explored_area_m2": 300.0, "distance_m": distances,
        "total_distance_m": sum(distances), "map_overlap": {"robot_1": 0.9, "merged": 0.6},
        "wall_time_s": 0.0, "scenario": scenario.to_dict(), "run_name": scenario.run_name,
        "level": dict(scenario.strategy_params).get("level"),
    }


def fake_runner(scenario, run_dir: Path) -> dict:
    """A top-level (picklable) runner that writes a run folder atomically, like write_run."""
    metrics = fake_metrics(scenario)
    with atomic_dir(run_dir, replace=True) as temp:
        (temp / "trace.csv").write_text("time_s,completeness\n0,0.1\n10,0.96\n")
        atomic_write_json(temp / "metrics.json", metrics)
    return metrics


def failing_runner(scenario, run_dir: Path) -> dict:
    if scenario.world == "warehouse" and scenario.strategy == "beta" and scenario.seed == 8:
        raise RuntimeError("strategy exploded")
    return fake_runner(scenario, run_dir)


class InterruptAfter:
    """Finishes ``count`` runs, then raises KeyboardInterrupt as Ctrl-C would."""

    def __init__(self, count: int) -> None:
        self.count = count

    def __call__(self, scenario, run_dir: Path) -> dict:
        if self.count == 0:
            raise KeyboardInterrupt
        self.count -= 1
        return fake_runner(scenario, run_dir)


def without_wall_clock(out: Path) -> list[dict]:
    """results.csv rows without the columns that measure the machine, not the run."""
    return [{k: v for k, v in row.items() if k not in ("wall_time_s", "real_time_factor")}
            for row in read_results_csv(out / "results.csv")]


def snapshot(out: Path) -> dict[str, tuple[int, bytes]]:
    return {str(p.relative_to(out)): (p.stat().st_mtime_ns, p.read_bytes())
            for p in sorted((out / "runs").rglob("*")) if p.is_file()}


# --------------------------------------------------------------------------------------------------
# Plans


def test_expansion_is_the_full_grid_in_order_with_common_seeds():
    plan = small_plan(starts=("near", "far"), robots=(2, 3))
    specs = plan.expand()
    assert len(specs) == 2 * 2 * 2 * 2 * 3
    assert specs[0].point == GridPoint("office", "near", "alpha", 2)
    assert [s.run for s in specs[:3]] == [1, 2, 3]
    assert specs[-1].point == GridPoint("warehouse", "far", "beta", 3)
    for spec in specs:  # run r of every grid point: seed root + r - 1
        assert spec.seed == spec.scenario.seed == 7 + spec.run - 1
        assert (spec.scenario.world, spec.scenario.start, spec.scenario.strategy,
                spec.scenario.robots) == tuple(spec.point)
    assert len({s.folder for s in specs}) == len(specs)
    assert specs[0].folder == "runs/n2/office_near_alpha_1"
    assert specs[0].scenario.run_name == "office_near_alpha_1"


def test_settings_reach_every_run_and_strategy_sections_only_their_strategy():
    plan = small_plan(settings={"sim.max_time": "60", "alpha.level": "5"},
                      strategy_settings={"beta": {"level": 9, "nav.goal_tolerance": 0.3}})
    alpha = plan.scenario(GridPoint("office", "near", "alpha", 2), 1)
    beta = plan.scenario(GridPoint("office", "near", "beta", 2), 1)
    assert alpha.sim.max_time == beta.sim.max_time == 60.0
    assert alpha.strategy_overrides() == {"level": "5"}
    assert beta.strategy_overrides() == {"level": 9}
    assert beta.nav.goal_tolerance == 0.3 and alpha.nav.goal_tolerance == 0.5
    plan.validate()


@pytest.mark.parametrize(("settings", "message"), [
    ({"sim.max_tim": 5}, "did you mean 'sim.max_time'"),
    ({"simm.max_time": 5}, "did you mean 'sim'"),
    ({"level": 5}, "name its strategy"),
    ({"seed": 5}, "axes"),
])
def test_bad_settings_are_refused(settings, message):
    with pytest.raises(ParameterError, match=message):
        small_plan(settings=settings).validate()


def test_unknown_world_and_strategy_are_refused_before_any_run(tmp_path):
    with pytest.raises(ParameterError, match="did you mean 'alpha'"):
        run_batch(small_plan(strategies=("alpah",)), tmp_path, runner=fake_runner)
    with pytest.raises(ValueError, match="did you mean 'office'"):
        run_batch(small_plan(worlds=("ofice",)), tmp_path, runner=fake_runner)
    assert not (tmp_path / "runs").exists()


def test_experiment_yaml_is_loaded_whole(tmp_path):
    path = tmp_path / "exp.yaml"
    path.write_text("name: t\nworlds: all\nstarts: [near, far]\nstrategies: alpha,beta\n"
                    "robots: 3\nruns: 4\nseed: 11\nsettings:\n  sim: {max_time: 90}\n"
                    "  alpha.level: 2\nstrategy_settings:\n  beta: {level: 3}\n")
    plan = load_plan(path)
    assert plan.worlds == ("blocks", "maze", "office", "warehouse")
    assert (plan.starts, plan.strategies, plan.robots) == (("near", "far"), ("alpha", "beta"), (3,))
    assert (plan.runs, plan.seed, plan.name) == (4, 11, "t")
    assert plan.settings == {"sim.max_time": 90, "alpha.level": 2}
    assert plan.strategy_settings == {"beta": {"level": 3}}
    assert plan_from_dict(plan.to_dict()) == plan


def test_experiment_yaml_refuses_unknown_keys(tmp_path):
    path = tmp_path / "exp.yaml"
    path.write_text("worlds: [office]\nrun: 3\n")
    with pytest.raises(ParameterError, match="unknown experiment key 'run'.*did you mean 'runs'"):
        load_plan(path)
    with pytest.raises(ParameterError, match="not found"):
        load_plan(tmp_path / "missing.yaml")
    with pytest.raises(ParameterError, match="integer"):
        plan_from_dict({"runs": "many"})


def test_defaults_are_the_thesis_grid():
    from mrexplore.world import BUILTIN_WORLDS

    plan = ExperimentPlan()
    assert plan.worlds == tuple(BUILTIN_WORLDS) == plan_from_dict({"worlds": "all"}).worlds
    assert (plan.starts, plan.strategies, plan.robots, plan.runs, plan.seed) == (
        ("near",), ("cfe", "rrt"), (3,), 10, 1)


def test_the_shipped_thesis_experiment_is_the_thesis_evaluation():
    plan = load_plan(Path(__file__).parents[2] / "examples" / "thesis.yaml")
    assert plan.worlds == ("blocks", "maze", "office", "warehouse")
    assert plan.starts == ("near", "far") and plan.strategies == ("cfe", "rrt")
    assert plan.robots == (3,) and plan.runs == 10
    assert len(plan.expand()) == 160


# --------------------------------------------------------------------------------------------------
# Batches


def test_serial_batch_writes_every_run_and_a_flat_results_table(tmp_path):
    seen = []
    summary = run_batch(small_plan(), tmp_path, runner=fake_runner,
                        progress=lambda *a: seen.append(a))
    assert (summary.total, summary.skipped, summary.ran, summary.failed) == (12, 0, 12, 0)
    assert seen[0] == (0, 0, 12) and seen[-1] == (12, 0, 12) and len(seen) == 13
    rows = read_results_csv(tmp_path / "results.csv")
    assert len(rows) == 12
    assert [(r["world"], r["strategy"], r["run"]) for r in rows[:4]] == [
        ("office", "alpha", 1), ("office", "alpha", 2), ("office", "alpha", 3),
        ("office", "beta", 1)]
    first = rows[0]
    metrics = fake_metrics(small_plan().expand()[0].scenario)
    assert first["seed"] == 7 and first["robots"] == 2
    assert first["r1_dist_m"] == metrics["distance_m"][0]
    assert first["r2_dist_m"] == metrics["distance_m"][1]
    assert first["map_overlap_merged"] == 0.6 and first["time_to_0.95"] == first[
        "exploration_time_s"]
    assert first["folder"] == "runs/n2/office_near_alpha_1" and first["complete"] is True
    assert "scenario" not in first
    assert (tmp_path / "experiment.yaml").is_file()


def test_a_raising_run_is_recorded_as_error_and_the_batch_goes_on(tmp_path):
    summary = run_batch(small_plan(), tmp_path, runner=failing_runner)
    assert (summary.ran, summary.failed) == (12, 1)
    bad = tmp_path / "runs/n2/warehouse_near_beta_2"
    metrics = read_metrics(bad)
    assert metrics["stop_reason"] == "error" and metrics["complete"] is False
    assert metrics["error"] == "RuntimeError: strategy exploded"
    assert metrics["scenario"]["seed"] == 8 and metrics["exploration_time_s"] is None
    assert "strategy exploded" in (bad / "error.txt").read_text()
    rows = read_results_csv(tmp_path / "results.csv")
    assert len(rows) == 12
    assert [r["stop_reason"] for r in rows].count("error") == 1
    # the error run is finished: a rerun skips it, unless asked to retry it
    again = run_batch(small_plan(), tmp_path, runner=failing_runner)
    assert (again.skipped, again.ran, again.failed) == (12, 0, 1)
    retried = run_batch(small_plan(), tmp_path, runner=fake_runner, retry_failed=True)
    assert (retried.ran, retried.failed) == (1, 0)
    assert read_metrics(bad)["stop_reason"] == "explored"
    assert not (bad / "error.txt").exists()


def test_input_errors_of_a_run_keep_their_plain_message(tmp_path):
    from mrexplore.errors import StartError

    def bad_start(scenario, run_dir):
        raise StartError("start pose 2 (1.0, 0.0) is in a wall")

    run_batch(small_plan(runs=1, worlds=("office",), strategies=("alpha",)), tmp_path,
              runner=bad_start)
    metrics = read_metrics(tmp_path / "runs/n2/office_near_alpha_1")
    assert metrics["error"] == "start pose 2 (1.0, 0.0) is in a wall"


def test_a_runner_that_writes_no_metrics_is_recorded_as_error(tmp_path):
    run_batch(small_plan(runs=1, worlds=("office",), strategies=("alpha",)), tmp_path,
              runner=lambda scenario, run_dir: {"stop_reason": "explored"})
    metrics = read_metrics(tmp_path / "runs/n2/office_near_alpha_1")
    assert metrics["stop_reason"] == "error" and "wrote no metrics.json" in metrics["error"]


def test_resume_after_an_interrupt_keeps_finished_runs_untouched(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        run_batch(small_plan(), tmp_path / "b", runner=InterruptAfter(5))
    out = tmp_path / "b"
    assert len(read_results_csv(out / "results.csv")) == 5  # written on the way out
    before = snapshot(out)
    assert len([k for k in before if k.endswith("metrics.json")]) == 5
    assert not [p for p in (out / "runs/n2").iterdir() if p.name.startswith(".")]
    summary = run_batch(small_plan(), out, runner=fake_runner)
    assert (summary.skipped, summary.ran) == (5, 7)
    after = snapshot(out)
    assert {k: after[k] for k in before} == before  # same mtimes, same bytes
    run_batch(small_plan(), tmp_path / "whole", runner=fake_runner)
    assert (out / "results.csv").read_text() == (tmp_path / "whole/results.csv").read_text()


def test_a_folder_of_another_experiment_is_refused(tmp_path):
    run_batch(small_plan(runs=1), tmp_path, runner=fake_runner)
    with pytest.raises(ValueError, match="other seed"):
        run_batch(small_plan(runs=1, seed=8), tmp_path, runner=fake_runner)
    with pytest.raises(ValueError, match="settings for alpha"):
        run_batch(small_plan(runs=1, settings={"alpha.level": 4}), tmp_path, runner=fake_runner)
    grown = run_batch(small_plan(runs=2), tmp_path, runner=fake_runner)  # more runs: fine
    assert (grown.skipped, grown.ran) == (4, 4)


def test_results_do_not_depend_on_the_worker_count(tmp_path):
    plan = small_plan(runs=2)
    serial = run_batch(plan, tmp_path / "one", runner=failing_runner, workers=1)
    parallel = run_batch(plan, tmp_path / "two", runner=failing_runner, workers=2)
    assert serial.failed == parallel.failed == 1
    assert without_wall_clock(tmp_path / "one") == without_wall_clock(tmp_path / "two")
    one = json.loads((tmp_path / "one/runs/n2/office_near_beta_2/metrics.json").read_text())
    two = json.loads((tmp_path / "two/runs/n2/office_near_beta_2/metrics.json").read_text())
    assert one == two


def test_without_dask_the_scheduler_option_gives_an_install_hint(tmp_path, monkeypatch):
    import sys

    from mrexplore.errors import InputError

    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails like uninstalled
    with pytest.raises(InputError, match=r"pip install 'mrexplore\[dask\]'"):
        run_batch(small_plan(runs=1), tmp_path, scheduler="tcp://127.0.0.1:1",
                  runner=fake_runner)


def test_interrupting_a_parallel_batch_keeps_finished_runs(tmp_path):
    def stop_after_two(done, failed, total):
        if done >= 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_batch(small_plan(), tmp_path, runner=fake_runner, workers=2, progress=stop_after_two)
    finished = [p for p in (tmp_path / "runs/n2").iterdir()
                if not p.name.startswith(".") and read_metrics(p) is not None]
    assert len(finished) >= 2
    summary = run_batch(small_plan(), tmp_path, runner=fake_runner, workers=2)
    assert summary.skipped == len(finished) and summary.skipped + summary.ran == 12
    assert len(read_results_csv(tmp_path / "results.csv")) == 12


# --------------------------------------------------------------------------------------------------
# The commands (on a local command group: the real one is mrexplore.cli's)


@pytest.fixture
def cli(monkeypatch):
    import click
    from click.testing import CliRunner

    from mrexplore.cli import batch as cli_batch
    from mrexplore.cli import report as cli_report
    from mrexplore.experiments import batch

    monkeypatch.setattr(batch, "simulate_run", failing_runner)
    app = click.Group()
    app.add_command(cli_batch.batch)
    app.add_command(cli_report.report)
    runner = CliRunner()
    return lambda *args: runner.invoke(app, [str(a) for a in args])


def test_batch_and_report_commands(cli, tmp_path):
    result = cli("batch", "--worlds", "office,warehouse", "--strategies", "alpha,beta",
                 "--robots", "2", "--runs", "3", "--seed", "7", "--workers", "1",
                 "--set", "sim.max_time=60", "--out", tmp_path)
    assert result.exit_code == 4, result.output  # one run failed
    assert "12 runs (0 already done, 12 run now, 1 failed)" in result.output
    assert "1 of 12 runs failed" in result.output
    rows = read_results_csv(tmp_path / "results.csv")
    assert len(rows) == 12 and rows[0]["seed"] == 7
    assert load_plan(tmp_path / "experiment.yaml").settings == {"sim.max_time": "60"}
    again = cli("batch", "--worlds", "office,warehouse", "--strategies", "alpha,beta",
                "--robots", "2", "--runs", "3", "--seed", "7", "--workers", "1",
                "--set", "sim.max_time=60", "--out", tmp_path)
    assert "12 already done, 0 run now" in again.output and again.exit_code == 4
    report = cli("report", tmp_path, "--baseline", "alpha", "--out", tmp_path / "rep")
    assert report.exit_code == 0, report.output
    assert "baseline alpha" in report.output and (tmp_path / "rep/report.md").is_file()


def test_batch_reads_an_experiment_file_and_options_override_it(cli, tmp_path):
    path = tmp_path / "exp.yaml"
    path.write_text("worlds: [office]\nstrategies: [alpha]\nrobots: 2\nruns: 4\n")
    result = cli("batch", "--config", path, "--runs", "2", "--workers", "1", "--out",
                 tmp_path / "b")
    assert result.exit_code == 0, result.output
    assert len(read_results_csv(tmp_path / "b/results.csv")) == 2


@pytest.mark.parametrize(("args", "message"), [
    (["--set", "sim.max_tim=3"], "did you mean 'sim.max_time'"),
    (["--worlds", "ofice"], "did you mean 'office'"),
    (["--robots", "two"], "integer"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "not both"),
])
def test_batch_input_errors_are_one_line_and_exit_2(cli, tmp_path, args, message):
    result = cli("batch", "--strategies", "alpha", "--out", tmp_path, *args)
    assert result.exit_code == 2
    assert message in result.output and "Traceback" not in result.output
    assert result.output.strip().startswith("error:") and len(result.output.splitlines()) == 1


def test_report_of_a_folder_that_is_no_batch_exits_2(cli, tmp_path):
    result = cli("report", tmp_path)
    assert result.exit_code == 2 and "not a batch folder" in result.output
