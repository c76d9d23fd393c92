"""Report tables against numbers worked out by hand on a small made-up results table."""

from __future__ import annotations

import json
import math
import re

import pytest
import yaml
from scipy import stats

from mrexplore.analysis.report import (
    bounds_of,
    choose_baseline,
    compare,
    incomplete_runs,
    load_batch,
    mean_ci,
    overlaps_lines,
    run_folder_problem,
    stats_lines,
    summary,
    write_report,
)
from mrexplore.errors import InputError
from mrexplore.experiments import ExperimentPlan
from mrexplore.io.records import read_results_csv, write_results_csv

T_975_3 = 3.182446305284263  # Student t, 97.5 % quantile, 3 degrees of freedom (t tables: 3.182)

CFE_TIME = [10.0, 12.0, 14.0, 16.0]  # thesis_time_per_ratio_s of w1, seeds 1..4
RRT_TIME = [20.0, 18.0, 22.0, 25.0]
CFE_OVERLAP = [0.5, 0.6, 0.55, None]  # the last run has no value
RRT_OVERLAP = [0.7, 0.75, 0.8, 0.72]


def record(strategy, world, seed, time_ratio, overlap, complete=True, stop="explored"):
    return {"world": world, "start": "near", "strategy": strategy, "robots": 2, "run": seed,
            "seed": seed, "folder": f"runs/n2/{world}_near_{strategy}_{seed}",
            "stop_reason": stop, "complete": complete, "thesis_time_per_ratio_s": time_ratio,
            "map_overlap_merged": overlap, "exploration_time_s": time_ratio,
            "sim_time_s": 99.0, "merged_free_m2": 300.5, "merged_occupied_m2": 20.25,
            "thesis_explored_ratio": 0.91, "r1_dist_m": 4.5, "r2_dist_m": 5.0,
            "map_overlap_robot_1": 0.9, "map_overlap_robot_2": 0.8}


def made_up() -> list[dict]:
    rows = []
    for seed in range(1, 5):
        rows.append(record("cfe", "w1", seed, CFE_TIME[seed - 1], CFE_OVERLAP[seed - 1]))
    for seed in range(1, 5):
        complete = seed != 2
        rows.append(record("rrt", "w1", seed, RRT_TIME[seed - 1], RRT_OVERLAP[seed - 1],
                           complete=complete, stop="explored" if complete else "time_limit"))
    # an error run: no metrics, left out of Table 1 and the summary, counted in Table 2
    rows.append(record("rrt", "w1", 5, None, None, complete=False, stop="error"))
    for seed in (1, 2):
        rows.append(record("cfe", "w2", seed, 30.0 + seed, 0.4))
        rows.append(record("rrt", "w2", seed, 40.0 + seed, 0.5))
    return rows


def row_of(table, **match):
    found = [r for r in table if all(r[k] == v for k, v in match.items())]
    assert len(found) == 1, found
    return found[0]


def test_table1_percent_difference_and_p_values():
    table = compare(made_up(), "rrt")
    time = row_of(table, world="w1", metric="thesis_time_per_ratio_s")
    assert time["strategy"] == "cfe" and time["baseline"] == "rrt"
    assert time["mean"] == 13.0 and time["mean_baseline"] == 21.25
    assert time["pct_diff"] == pytest.approx((13.0 - 21.25) / 21.25 * 100)  # -38.82 %
    assert time["pct_diff"] == pytest.approx(-38.8235294)
    assert (time["n"], time["n_baseline"], time["n_pairs"]) == (4, 4, 4)
    assert time["p_welch"] == stats.ttest_ind(CFE_TIME, RRT_TIME, equal_var=False).pvalue
    assert time["p_paired"] == stats.ttest_rel(CFE_TIME, RRT_TIME).pvalue
    assert time["p_wilcoxon"] == stats.wilcoxon(CFE_TIME, RRT_TIME).pvalue
    assert time["p_welch"] != time["p_paired"]


def test_table1_leaves_out_missing_values_and_pairs_by_seed():
    overlap = row_of(compare(made_up(), "rrt"), world="w1", metric="map_overlap_merged")
    cfe, rrt = [0.5, 0.6, 0.55], RRT_OVERLAP
    assert (overlap["n"], overlap["n_baseline"], overlap["n_pairs"]) == (3, 4, 3)
    assert overlap["mean"] == pytest.approx(0.55)
    assert overlap["pct_diff"] == pytest.approx((0.55 - 0.7425) / 0.7425 * 100)
    assert overlap["p_welch"] == stats.ttest_ind(cfe, rrt, equal_var=False).pvalue
    assert overlap["p_paired"] == stats.ttest_rel(cfe, rrt[:3]).pvalue


def test_table1_degenerate_samples_are_not_given_a_p_value():
    # w2: every run of a strategy has the same overlap: scipy says p = 0 (t = -inf); no test can
    # tell two constant samples apart, so the table says why it has no p-value
    overlap = row_of(compare(made_up(), "rrt"), world="w2", metric="map_overlap_merged")
    assert overlap["pct_diff"] == pytest.approx(-20.0) and overlap["pct_note"] == ""
    assert math.isnan(overlap["p_welch"]) and overlap["p_welch_note"] == "no variance"
    assert math.isnan(overlap["p_paired"]) and overlap["p_paired_note"] == "no variance"
    same = [r | {"map_overlap_merged": 0.5} for r in made_up()]
    equal = row_of(compare(same, "rrt"), world="w2", metric="map_overlap_merged")
    assert equal["pct_diff"] == 0.0
    assert math.isnan(equal["p_welch"]) and math.isnan(equal["p_paired"])
    assert math.isnan(equal["p_wilcoxon"]) and equal["p_wilcoxon_note"] == "no variance"
    missing = row_of(compare(made_up(), "rrt"), world="w2", metric="total_distance_m")
    assert missing["n"] == 0 and math.isnan(missing["pct_diff"])
    assert missing["pct_note"] == "no values" and missing["p_welch_note"] == "n < 2"


def test_table1_one_flat_sample_still_gets_welch_and_constant_shift_gets_no_paired_test():
    # cfe w2 constant 0.4 but rrt varies: Welch is defined; paired differences vary too
    rows = made_up()
    for r in rows:
        if r["world"] == "w2" and r["strategy"] == "rrt":
            r["map_overlap_merged"] = 0.5 + 0.1 * r["seed"]
    overlap = row_of(compare(rows, "rrt"), world="w2", metric="map_overlap_merged")
    # by hand: se = sqrt(0 / 2 + 0.005 / 2) = 0.05, t = (0.4 - 0.65) / 0.05 = -5, Welch df = 1
    assert overlap["p_welch_note"] == ""
    assert overlap["p_welch"] == pytest.approx(2 * stats.t.sf(5.0, 1))
    # a constant shift between paired runs: differences have no variance
    for r in rows:
        if r["world"] == "w2":
            r["map_overlap_merged"] = r["seed"] + (1.0 if r["strategy"] == "rrt" else 0.0)
    shift = row_of(compare(rows, "rrt"), world="w2", metric="map_overlap_merged")
    assert shift["p_welch_note"] == "" and shift["p_paired_note"] == "no variance"
    one = [r for r in made_up() if not (r["world"] == "w2" and r["seed"] == 2)]
    single = row_of(compare(one, "rrt"), world="w2", metric="map_overlap_merged")
    assert single["p_welch_note"] == single["p_paired_note"] == "n < 2"


def test_table1_is_empty_with_one_strategy_and_baseline_is_chosen_like_the_thesis():
    only_cfe = [r for r in made_up() if r["strategy"] == "cfe"]
    assert compare(only_cfe, "cfe") == []
    assert choose_baseline(["cfe", "rrt"]) == "rrt"
    assert choose_baseline(["nearest", "cfe"]) == "nearest"
    assert choose_baseline(["cfe", "rrt"], "cfe") == "cfe"
    with pytest.raises(InputError, match="did you mean 'rrt'"):
        choose_baseline(["cfe", "rrt"], "rtt")


def test_table2_counts_incomplete_runs_per_strategy_and_world():
    table = incomplete_runs(made_up())
    assert row_of(table, strategy="rrt", world="w1") | {} == {
        "strategy": "rrt", "world": "w1", "start": "near", "robots": 2, "runs": 5,
        "incomplete": 2, "errors": 1, "left_out": 0}
    assert row_of(table, strategy="cfe", world="w1")["incomplete"] == 0
    assert row_of(table, strategy="rrt", world="w2")["runs"] == 2
    assert len(table) == 4


def test_mean_and_t_interval_by_hand():
    result = mean_ci(CFE_TIME)
    std = math.sqrt((9 + 1 + 1 + 9) / 3)  # deviations from the mean 13: -3, -1, 1, 3
    half = T_975_3 * std / math.sqrt(4)
    assert result["n"] == 4 and result["mean"] == 13.0
    assert result["std"] == pytest.approx(std)
    assert result["ci_low"] == pytest.approx(13.0 - half)  # 8.8915
    assert result["ci_high"] == pytest.approx(13.0 + half)  # 17.1085
    assert result["ci_low"] == pytest.approx(8.89150, abs=1e-4)
    single = mean_ci([2.0])
    assert single["mean"] == 2.0 and math.isnan(single["std"]) and math.isnan(single["ci_low"])


def test_summary_covers_every_metric_per_group_without_error_runs():
    table = summary(made_up())
    rrt_time = row_of(table, world="w1", strategy="rrt", metric="thesis_time_per_ratio_s")
    assert rrt_time["n"] == 4 and rrt_time["mean"] == 21.25
    metrics = {r["metric"] for r in table}
    assert {"thesis_time_per_ratio_s", "map_overlap_merged", "r1_dist_m", "sim_time_s"} <= metrics
    assert not metrics & {"run", "seed", "robots", "complete"}


def test_seed_text_files_in_thesis_column_order():
    lines = stats_lines(made_up())
    assert lines[0] == "w1\tnear\t1\t10\t300.5\t20.25\t0.91\t4.5\t5"
    incomplete = [line for line in lines if line.startswith("w1\tnear\t2\t99")]
    assert len(incomplete) == 1  # rrt run 2 ended early: its end time, like save.sh
    assert len(lines) == 12  # the error run has no line
    assert overlaps_lines(made_up())[0] == "w1\tnear\t1\t0.9\t0.8\t0.5"


def test_write_report_writes_markdown_csv_twins_and_figures(tmp_path):
    records = made_up()
    write_results_csv(records, tmp_path / "results.csv")
    for r in records:
        folder = tmp_path / r["folder"]
        folder.mkdir(parents=True)
        (folder / "trace.csv").write_text(
            "time_s,completeness,explored_area_m2,thesis_explored_ratio,r1_x,r1_y,r1_yaw,r1_dist_m,"
            "r2_x,r2_y,r2_yaw,r2_dist_m\n0,0.1,1,0.1,0,0,0,0,1,0,0,0\n5,0.9,9,0.9,2,1,0,2,1,3,0,3\n")
    files = write_report(tmp_path, baseline="rrt")
    out = tmp_path / "report"
    assert files.report == out / "report.md" and files.runs == 13 and files.incomplete == 2
    text = files.report.read_text()
    assert "Table 1" in text and "Table 2" in text and "-38.8" in text
    table1 = read_results_csv(out / "table1.csv")
    assert row_of(table1, world="w1", metric="thesis_time_per_ratio_s")["n_pairs"] == 4
    assert len(read_results_csv(out / "table2.csv")) == 4
    assert (out / "summary.csv").is_file()
    assert (out / "stats.txt").read_text().splitlines() == stats_lines(records)
    names = sorted(p.name for p in files.figures)
    assert "box_near_n2.png" in names and "completeness_near_n2.png" in names
    assert "trajectories_w1_near_n2_rrt.png" in names
    assert all(p.stat().st_size > 1000 for p in files.figures)
    with pytest.raises(InputError, match="not a batch folder"):
        write_report(tmp_path / "nothing")


# --------------------------------------------------------------------------------------------------
# Honest statistics: why a number is missing, and intervals inside their quantity's range


def test_mean_ci_says_why_an_interval_is_missing_or_degenerate():
    assert mean_ci([3.0])["note"] == "n < 2"
    flat = mean_ci([0.1 * 3, 0.1 * 3])  # exactly equal values, whatever their rounding
    assert flat["note"] == "no variance" and flat["std"] == 0.0
    assert mean_ci(CFE_TIME)["note"] == ""
    assert mean_ci([])["note"] == "no values"


def test_bounds_come_from_the_metric_of_each_column():
    assert bounds_of("exploration_time_s") == (0.0, None)
    assert bounds_of("r3_dist_m") == (0.0, None)
    assert bounds_of("time_to_0.95") == (0.0, None)
    assert bounds_of("map_overlap_robot_2") == (0.0, 1.0)
    assert bounds_of("completeness") == (0.0, 1.0)
    assert bounds_of("not_a_metric") == (None, None)


def test_summary_keeps_the_unclipped_interval_and_flags_it():
    rows = [record("cfe", "w1", seed, t, 0.5) for seed, t in ((1, 10.0), (2, 100.0))]
    rows += [record("rrt", "w1", seed, 50.0, 0.5) for seed in (1, 2)]
    time = row_of(summary(rows), strategy="cfe", metric="thesis_time_per_ratio_s")
    half = stats.t.ppf(0.975, 1) * stats.tstd([10.0, 100.0]) / math.sqrt(2)
    assert time["ci_low"] == pytest.approx(55.0 - half) and time["ci_low"] < 0
    assert time["ci_clipped"] is True
    flat = row_of(summary(rows), strategy="rrt", metric="thesis_time_per_ratio_s")
    assert flat["note"] == "no variance" and flat["ci_clipped"] is False


def _batch(tmp_path, rows):
    write_results_csv(rows, tmp_path / "results.csv")
    return write_report(tmp_path, figures=False)


def test_report_md_clips_marks_and_explains(tmp_path):
    rows = [record("cfe", "w1", seed, t, c) for seed, t, c in ((1, 10.0, 0.9), (2, 100.0, 1.0))]
    rows += [record("rrt", "w1", seed, 50.0, 0.5) for seed in (1, 2)]
    for r, completeness in zip(rows, (0.9, 1.0, 0.9, 0.9), strict=True):
        r["completeness"] = completeness
    text = _batch(tmp_path, rows).report.read_text()
    assert "[0*, " in text and "interval clipped at 0: the quantity cannot be negative" in text
    assert ", 1*]" in text and "interval clipped at 1" in text  # cfe completeness 0.95 +- 3.2
    assert "n/a (no variance)" in text  # rrt's constant time
    unclipped = read_results_csv(tmp_path / "report" / "summary.csv")
    time = row_of(unclipped, strategy="cfe", metric="thesis_time_per_ratio_s")
    assert time["ci_low"] < 0 and time["ci_clipped"] is True


def test_report_md_shows_single_runs_as_n_a(tmp_path):
    rows = [record("cfe", "w1", 1, 10.0, 0.5), record("rrt", "w1", 1, 20.0, 0.6)]
    text = _batch(tmp_path, rows).report.read_text()
    assert "n/a (n < 2); n 1/1" in text and "n/a (n < 2); pairs 1" in text
    assert not re.search(r"\bnan\b", text, re.IGNORECASE)


# --------------------------------------------------------------------------------------------------
# Runs left out: every run of the plan is accounted for


def test_run_folder_problem_names_missing_and_corrupt(tmp_path):
    assert run_folder_problem(tmp_path / "none") == ("missing", "no run folder")
    folder = tmp_path / "run"
    folder.mkdir()
    assert run_folder_problem(folder) == ("missing", "the run folder has no metrics.json")
    (folder / "metrics.json").write_text('{"stop_reason": ')
    reason, detail = run_folder_problem(folder)
    assert reason == "corrupt" and detail.startswith("metrics.json is not valid JSON")
    (folder / "metrics.json").write_text("[1, 2]")
    assert run_folder_problem(folder) == ("corrupt", "metrics.json holds a list, not a record")
    (folder / "metrics.json").write_text('{"complete": true}')
    assert run_folder_problem(folder) == ("corrupt", "metrics.json has no stop_reason")
    (folder / "metrics.json").write_text('{"stop_reason": "explored"}')
    assert run_folder_problem(folder) is None


def _planned_batch(tmp_path):
    """A plan of 4 runs on disk: run 1 of each strategy fine, nearest 2 corrupt, cfe 2 absent."""
    plan = ExperimentPlan(worlds=("warehouse",), strategies=("nearest", "cfe"), robots=(2,), runs=2)
    (tmp_path / "experiment.yaml").write_text(yaml.safe_dump(plan.to_dict()))
    specs = plan.expand()
    for spec in specs:
        folder = tmp_path / spec.folder
        if spec.point.strategy == "cfe" and spec.run == 2:
            continue
        folder.mkdir(parents=True)
        metrics = {"stop_reason": "explored", "complete": True, "exploration_time_s": 10.0 * spec.run}
        (folder / "metrics.json").write_text(json.dumps(metrics))
    corrupt = tmp_path / specs[1].folder / "metrics.json"
    corrupt.write_text("{not json")
    return plan, specs


def test_load_batch_lists_every_run_without_a_record(tmp_path):
    plan, specs = _planned_batch(tmp_path)
    batch = load_batch(tmp_path)  # no results.csv: every record from its folder
    assert batch.planned == 4
    assert [r["folder"] for r in batch.records] == [specs[0].folder, specs[2].folder]
    assert [(x.folder, x.reason) for x in batch.left_out] == [
        (specs[1].folder, "corrupt"), (specs[3].folder, "missing")]
    assert batch.left_out[0].grid["strategy"] == "nearest" and batch.left_out[0].grid["run"] == 2
    # a results.csv that lacks a finished run (written before it ended): the folder fills it in
    write_results_csv(batch.records[:1], tmp_path / "results.csv")
    again = load_batch(tmp_path)
    assert [r["folder"] for r in again.records] == [specs[0].folder, specs[2].folder]
    # a results.csv row whose metrics.json broke afterwards: the row is used, and said so
    (tmp_path / specs[0].folder / "metrics.json").write_text("")
    damaged = load_batch(tmp_path)
    assert [x.folder for x in damaged.damaged] == [specs[0].folder]
    assert len(damaged.records) == 2 and len(damaged.left_out) == 2


def test_report_lists_and_counts_runs_left_out(tmp_path):
    _, specs = _planned_batch(tmp_path)
    files = write_report(tmp_path, figures=False)
    assert (files.runs, files.incomplete, files.corrupt, files.missing) == (4, 0, 1, 1)
    text = files.report.read_text()
    assert "## Runs left out" in text
    assert f"`{specs[1].folder}` | nearest | warehouse | 2 | corrupt: metrics.json is not valid" in text
    assert f"`{specs[3].folder}` | cfe | warehouse | 2 | missing: no run folder" in text
    assert "4 runs (0 incomplete, 1 corrupt, 1 missing" in text
    table2 = read_results_csv(tmp_path / "report" / "table2.csv")
    assert [(r["strategy"], r["runs"], r["left_out"]) for r in table2] == [
        ("nearest", 1, 1), ("cfe", 1, 1)]
    assert "1 / 1 (1 left out)" not in text and "0 / 1 (1 left out)" in text


def test_a_batch_with_only_broken_runs_says_so(tmp_path):
    _, specs = _planned_batch(tmp_path)
    for spec in (specs[0], specs[2]):
        (tmp_path / spec.folder / "metrics.json").unlink()
    with pytest.raises(InputError, match=r"no finished runs yet \(1 corrupt, 3 missing\)"):
        write_report(tmp_path, figures=False)


def test_incomplete_runs_counts_groups_known_only_from_left_out_runs(tmp_path):
    _planned_batch(tmp_path)
    batch = load_batch(tmp_path)
    rows = incomplete_runs(batch.records[:1], batch.left_out)
    cfe = row_of(rows, strategy="cfe")
    assert (cfe["runs"], cfe["incomplete"], cfe["left_out"]) == (0, 0, 1)
