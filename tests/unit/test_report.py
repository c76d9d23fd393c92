"""Report tables against numbers worked out by hand on a small made-up results table."""

from __future__ import annotations

import math

import pytest
from scipy import stats

from mrexplore.analysis.report import (
    choose_baseline,
    compare,
    incomplete_runs,
    mean_ci,
    overlaps_lines,
    stats_lines,
    summary,
    write_report,
)
from mrexplore.errors import InputError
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


def test_table1_degenerate_samples_give_scipys_answer_without_warnings():
    # w2: every run of a strategy has the same overlap (zero variance; scipy would warn)
    overlap = row_of(compare(made_up(), "rrt"), world="w2", metric="map_overlap_merged")
    assert overlap["pct_diff"] == pytest.approx(-20.0)
    assert overlap["p_welch"] == 0.0 and overlap["p_paired"] == 0.0  # t = -inf
    same = [r | {"map_overlap_merged": 0.5} for r in made_up()]
    equal = row_of(compare(same, "rrt"), world="w2", metric="map_overlap_merged")
    assert equal["pct_diff"] == 0.0
    assert math.isnan(equal["p_welch"]) and math.isnan(equal["p_paired"])
    assert not equal["p_wilcoxon"] < 1.0  # all differences zero: 1 or NaN by scipy version
    missing = row_of(compare(made_up(), "rrt"), world="w2", metric="total_distance_m")
    assert missing["n"] == 0 and math.isnan(missing["pct_diff"])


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
        "incomplete": 2, "errors": 1}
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
