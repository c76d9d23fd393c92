"""Parameter axes of a batch: plan expansion and naming, bad axes, results.csv, resume, report."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mrexplore.analysis.axes import by_rows
from mrexplore.analysis.report import compare, summary, write_report
from mrexplore.analysis.stats import metric_columns
from mrexplore.errors import InputError
from mrexplore.experiments import ExperimentPlan, load_plan, plan_from_dict, run_batch
from mrexplore.io.atomic import atomic_dir, atomic_write_json
from mrexplore.io.records import read_results_csv, write_results_csv
from mrexplore.params import ParameterError


def fake_runner(scenario, run_dir: Path) -> dict:
    """A cheap top-level runner: writes a run folder atomically with a made-up record."""
    metrics = {"world": scenario.world, "start": scenario.start, "strategy": scenario.strategy,
               "robots": scenario.robots, "seed": scenario.seed, "stop_reason": "explored",
               "complete": True, "error": None, "completeness": 0.96,
               "exploration_time_s": 100.0 + scenario.lidar.beams / 10 + scenario.seed,
               "scenario": scenario.to_dict(), "run_name": scenario.run_name}
    with atomic_dir(run_dir, replace=True) as temp:
        atomic_write_json(temp / "metrics.json", metrics)
    return metrics


def axes_plan(**changes) -> ExperimentPlan:
    fields = {"worlds": ("office", "warehouse"), "starts": ("near",), "strategies": ("cfe",),
              "robots": (2,), "runs": 2, "seed": 7,
              "axes": {"lidar.beams": ["180", "360"], "robot.acc_lin": [0.2, "0.4"]}}
    fields.update(changes)
    return ExperimentPlan(**fields)


# --------------------------------------------------------------------------------------------------
# Plans


def test_axes_cross_the_grid_with_typed_values_and_readable_unique_folders():
    plan = axes_plan()
    assert plan.axes == {"lidar.beams": (180, 360), "robot.acc_lin": (0.2, 0.4)}
    specs = plan.expand()
    assert len(specs) == 2 * 2 * 2 * 2  # worlds x beams x acc_lin x runs
    # the last axis varies fastest, runs innermost; every cell keeps the common seeds
    assert [dict(s.axes) for s in specs[:4:2]] == [{"lidar.beams": 180, "robot.acc_lin": 0.2},
                                                   {"lidar.beams": 180, "robot.acc_lin": 0.4}]
    assert [s.seed for s in specs[:4]] == [7, 8, 7, 8]
    first = specs[0]
    assert first.folder == "runs/n2/office_near_cfe_lidar.beams-180_robot.acc_lin-0.2_1"
    assert len({s.folder for s in specs}) == len(specs)
    for spec in specs:  # the value reaches the scenario of the run
        assert spec.scenario.lidar.beams == dict(spec.axes)["lidar.beams"]
        assert spec.scenario.robot.acc_lin == dict(spec.axes)["robot.acc_lin"]
    assert first.grid() == {"world": "office", "start": "near", "strategy": "cfe", "robots": 2,
                            "lidar.beams": 180, "robot.acc_lin": 0.2, "run": 1, "seed": 7,
                            "folder": first.folder}
    assert plan.describe() == ("2 worlds x 1 start x 1 strategy x 1 team size x lidar.beams "
                               "(180, 360) x robot.acc_lin (0.2, 0.4) x 2 runs = 16 runs")


def test_a_plan_without_axes_is_unchanged():
    plan = axes_plan(axes={})
    assert plan.axis_values() == [()]
    assert plan.expand()[0].folder == "runs/n2/office_near_cfe_1"
    assert "axes" not in plan.to_dict()


def test_experiment_yaml_axes_nested_flat_or_comma_separated_and_round_trip(tmp_path):
    path = tmp_path / "exp.yaml"
    path.write_text("worlds: [office]\nstrategies: [cfe, cfe-thesis]\nruns: 1\naxes:\n"
                    "  lidar.beams: 180,720\n  robot: {acc_lin: [0.2, 0.4]}\n"
                    "  cfe.c_weight: [1, 3]\n  nav.controller: follower\n")
    plan = load_plan(path)
    assert plan.axes == {"lidar.beams": (180, 720), "robot.acc_lin": (0.2, 0.4),
                         "cfe.c_weight": (1.0, 3.0), "nav.controller": ("follower",)}
    assert plan_from_dict(plan.to_dict()) == plan
    specs = plan.expand()
    assert len(specs) == 2 * 2 * 2 * 2  # strategies x beams x acc_lin x c_weight
    thesis = [s for s in specs if s.point.strategy == "cfe-thesis"][-1]
    assert dict(thesis.scenario.strategy_params)["c_weight"] == 3.0  # reaches the preset too
    assert thesis.scenario.nav.controller == "follower"
    assert "_cfe.c_weight-3.0_nav.controller-follower_1" in thesis.folder


@pytest.mark.parametrize(("axes", "message"), [
    ({"seed": [1, 2]}, "axis 'seed' duplicates a built-in axis"),
    ({"worlds": ["maze"]}, "axis 'worlds' duplicates a built-in axis"),
    ({"robots": [2, 3]}, "axis 'robots' duplicates a built-in axis"),
    ({"lidar.beam": [90]}, "unknown parameter 'lidar.beam' (did you mean 'lidar.beams'?)"),
    ({"lidr.beams": [90]}, "unknown section 'lidr' in axis 'lidr.beams' (did you mean 'lidar'?)"),
    ({"lidar.beams": [90, "-5"]}, "axis lidar.beams = -5 is out of range: must be an integer >= 1"),
    ({"lidar.beams": ["many"]}, "axis lidar.beams: 'many' is not a valid int"),
    ({"lidar.beams": [90, 90.0]}, "axis lidar.beams lists the value 90 twice"),
    ({"lidar.beams": []}, "axis 'lidar.beams' lists no values"),
    ({"nav.controller": ["rollout", "dwa"]}, "nav.controller = 'dwa' is out of range"),
    ({"c_weight": [1, 2]}, "axis 'c_weight': name its section or strategy"),
    ({"cfe.c_weight": [1, 2]}, "is a parameter of strategy 'cfe', but the experiment also runs 'rrt'"),
])
def test_bad_axes_are_refused_naming_key_and_value(axes, message):
    with pytest.raises(ParameterError) as caught:
        axes_plan(strategies=("cfe", "rrt"), axes=axes)
    assert message in str(caught.value)


def test_an_axis_that_is_also_a_setting_and_a_bad_combination_are_refused():
    with pytest.raises(ParameterError, match="'lidar.beams' is both an axis and a setting"):
        axes_plan(settings={"lidar.beams": 90})
    with pytest.raises(ParameterError, match="strategy_settings key of 'cfe'"):
        axes_plan(axes={"cfe.c_weight": [1, 2]}, strategy_settings={"cfe": {"c_weight": 4}})
    plan = axes_plan(axes={"lidar.range_min": [0.1, 80]})  # each value alone is in range
    with pytest.raises(ParameterError, match=r"need lidar.range_min < lidar.range_max \(at axis "
                                             r"values lidar.range_min = 80.0\)"):
        plan.validate()


# --------------------------------------------------------------------------------------------------
# Batches (fake runner) and results.csv


def test_results_csv_has_one_column_per_axis_and_a_batch_resumes(tmp_path):
    plan = axes_plan(axes={"lidar.beams": [180, 360]})
    summary_1 = run_batch(plan, tmp_path, runner=fake_runner)
    assert (summary_1.total, summary_1.ran) == (8, 8)
    header = (tmp_path / "results.csv").read_text().splitlines()[0].split(",")
    assert header[:8] == ["world", "start", "strategy", "robots", "lidar.beams", "run", "seed",
                          "folder"]
    rows = read_results_csv(tmp_path / "results.csv")
    assert [r["lidar.beams"] for r in rows] == [180, 180, 360, 360] * 2
    scenario = json.loads((tmp_path / rows[2]["folder"] / "metrics.json").read_text())["scenario"]
    assert scenario["lidar"]["beams"] == 360
    assert load_plan(tmp_path / "experiment.yaml").axes == {"lidar.beams": (180, 360)}
    again = run_batch(plan, tmp_path, runner=fake_runner)
    assert (again.skipped, again.ran) == (8, 0)
    grown = run_batch(axes_plan(axes={"lidar.beams": [180, 360, 720]}), tmp_path,
                      runner=fake_runner)  # a new value: only its runs are run
    assert (grown.total, grown.skipped, grown.ran) == (12, 8, 4)
    assert len(read_results_csv(tmp_path / "results.csv")) == 12


# --------------------------------------------------------------------------------------------------
# Report: strategies compared and runs paired within one axis value


def records_with_axis() -> list[dict]:
    rows = []
    for beams, offset in ((180, 100.0), (720, 0.0)):
        for strategy, base in (("cfe", 10.0), ("rrt", 20.0)):
            for seed in (1, 2, 3):
                rows.append({"world": "w1", "start": "near", "strategy": strategy, "robots": 2,
                             "lidar.beams": beams, "run": seed, "seed": seed,
                             "folder": f"runs/n2/w1_near_{strategy}_lidar.beams-{beams}_{seed}",
                             "stop_reason": "explored", "complete": True,
                             "exploration_time_s": offset + base + seed})
    return rows


def test_tables_group_by_the_axis_and_it_is_no_metric():
    records = records_with_axis()
    assert "lidar.beams" not in metric_columns(records, ["lidar.beams"])
    table1 = [r for r in compare(records, "rrt", ["exploration_time_s"], axes=["lidar.beams"])]
    assert [(r["lidar.beams"], r["n"], r["n_pairs"]) for r in table1] == [(180, 3, 3), (720, 3, 3)]
    assert table1[0]["pct_diff"] == pytest.approx((112 - 122) / 122 * 100)
    assert table1[1]["pct_diff"] == pytest.approx((12 - 22) / 22 * 100)
    rows = summary(records, axes=["lidar.beams"])
    cfe_720 = [r for r in rows if r["strategy"] == "cfe" and r["lidar.beams"] == 720
               and r["metric"] == "exploration_time_s"]
    assert len(cfe_720) == 1 and cfe_720[0]["mean"] == 12.0 and cfe_720[0]["n"] == 3
    by = by_rows(records, "lidar.beams", ["lidar.beams"], ["exploration_time_s"])
    assert [(r["strategy"], r["lidar.beams"], r["mean"]) for r in by] == [
        ("cfe", 180, 112.0), ("rrt", 180, 122.0), ("cfe", 720, 12.0), ("rrt", 720, 22.0)]


def test_report_draws_metrics_against_the_axis(tmp_path):
    write_results_csv(records_with_axis(), tmp_path / "results.csv", ["lidar.beams"])
    files = write_report(tmp_path, metrics=["exploration_time_s"])
    out = tmp_path / "report"
    by = read_results_csv(out / "by_lidar.beams.csv")
    assert {(r["strategy"], r["lidar.beams"]) for r in by} == {
        ("cfe", 180), ("rrt", 180), ("cfe", 720), ("rrt", 720)}
    figure = out / "figures" / "by_lidar.beams_near_n2.png"
    assert figure in files.figures and figure.stat().st_size > 5000
    assert (out / "figures" / "box_near_n2_lidar.beams-720.png") in files.figures
    text = (out / "report.md").read_text()
    assert "| world | start | robots | lidar.beams | strategy |" in text
    assert "rrt" in text and "lidar.beams 720" in text and "by_lidar.beams.csv" in text
    with pytest.raises(InputError, match="--by 'lidar.beam' is not an axis"):
        write_report(tmp_path, by=["lidar.beam"])
    with pytest.raises(InputError, match="--metric 'exploration_tim'"):
        write_report(tmp_path, metrics=["exploration_tim"])


# --------------------------------------------------------------------------------------------------
# The command line, and one tiny real batch


@pytest.fixture
def cli():
    import click
    from click.testing import CliRunner

    from mrexplore.cli import batch as cli_batch
    from mrexplore.cli import report as cli_report

    app = click.Group()
    app.add_command(cli_batch.batch)
    app.add_command(cli_report.report)
    runner = CliRunner()
    return lambda *args: runner.invoke(app, [str(a) for a in args])


@pytest.mark.parametrize(("args", "message"), [
    (["--axis", "lidar.beams=90,-5"], "axis lidar.beams = -5 is out of range"),
    (["--axis", "lidar.beams"], "--axis expects key=value,value,..., got 'lidar.beams'"),
    (["--axis", "lidar.beams="], "--axis lidar.beams lists no values"),
    (["--axis", "seed=1,2"], "axis 'seed' duplicates a built-in axis"),
    (["--axis", "lidar.beams=90", "--axis", "lidar.beams=180"], "'lidar.beams' is given twice"),
    (["--axis", "sim.max_tim=5,10"], "did you mean 'sim.max_time'"),
])
def test_bad_axis_options_are_one_line_exit_2_before_any_run(cli, tmp_path, args, message):
    result = cli("batch", "--worlds", "office", "--strategies", "nearest", "--out", tmp_path / "b",
                 *args)
    assert result.exit_code == 2, result.output
    assert result.output.startswith("error:") and len(result.output.splitlines()) == 1
    assert message in result.output and not (tmp_path / "b").exists()


@pytest.mark.slow
def test_a_tiny_real_batch_with_an_axis_and_its_report(cli, tmp_path):
    out = tmp_path / "b"
    result = cli("batch", "--worlds", "office", "--strategies", "nearest", "--robots", "1",
                 "--runs", "1", "--axis", "lidar.beams=45,180", "--set", "sim.max_time=8",
                 "--workers", "1", "--out", out)
    assert result.exit_code == 0, result.output
    assert "plan: 1 world x 1 start x 1 strategy x 1 team size x lidar.beams (45, 180) x 1 run " \
           "= 2 runs" in result.output
    rows = read_results_csv(out / "results.csv")
    assert [r["lidar.beams"] for r in rows] == [45, 180]
    for row in rows:  # the value reached the simulated run, not only the table
        metrics = json.loads((out / row["folder"] / "metrics.json").read_text())
        assert metrics["scenario"]["lidar"]["beams"] == row["lidar.beams"]
        assert Path(row["folder"]).name == f"office_near_nearest_lidar.beams-{row['lidar.beams']}_1"
    assert rows[0]["explored_area_m2"] != rows[1]["explored_area_m2"]  # fewer beams see less
    report = cli("report", out, "--by", "lidar.beams", "--metric", "completeness")
    assert report.exit_code == 0, report.output
    assert (out / "report/figures/by_lidar.beams_near_n1.png").is_file()
    bad = cli("report", out, "--by", "lidar.beam")
    assert bad.exit_code == 2 and "did you mean 'lidar.beams'" in bad.output


def test_the_shipped_axes_example_is_valid_and_says_its_size():
    path = Path(__file__).resolve().parents[2] / "examples" / "axes.yaml"
    plan = load_plan(path)
    plan.validate()
    assert plan.axes == {"lidar.beams": (180, 360, 720), "lidar.noise_sigma": (0.01, 0.05)}
    assert len(plan.expand()) == 120 and "= 120 runs" in plan.describe()
    assert plan.expand()[0].folder in path.read_text()  # the folder name its comment shows
