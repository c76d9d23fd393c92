"""The one metrics record: each metric computed from hand-made evidence, the error record, the flat
columns, the thesis' text lines column by column."""

from __future__ import annotations

import numpy as np
import pytest

from mrexplore.evaluation.metrics import THRESHOLDS, Trace
from mrexplore.evaluation.record import (
    IDENTITY,
    METRICS,
    PROVENANCE,
    TABLE1,
    Evidence,
    error_record,
    flat_record,
    run_record,
    thesis_overlaps_line,
    thesis_stats_line,
)
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN


def make_trace() -> Trace:
    trace = Trace(n_robots=2)
    for t, c in [(0.0, 0.0), (0.5, 0.3), (1.0, 0.6), (1.5, 0.92), (2.0, 0.96)]:
        trace.add(t, c, 10 * c, c / 2, [(t, 0.0, 0.1), (0.0, t, -0.1)], [t, 2 * t])
    return trace


def evidence(stop_at=0.9, distances=(3.0, 5.0), wall=0.5, **changes) -> Evidence:
    """12 known merged cells of 1 m^2 (10 free, 2 occupied); the world's known area is 15 m^2,
    so the thesis' explored ratio is 0.8."""
    merged = np.full((4, 5), UNKNOWN, dtype=np.int8)
    merged.flat[:10] = FREE
    merged.flat[10:12] = OCCUPIED
    robot_a = merged.copy()
    robot_b = np.full_like(merged, UNKNOWN)
    robot_b.flat[:4] = FREE
    truth = np.full_like(merged, FREE)
    truth.flat[9:13] = OCCUPIED
    fields = dict(trace=make_trace(), stop_at=stop_at, distances=tuple(distances), merged=merged,
                  robot_maps=(robot_a, robot_b), truth=truth, resolution=1.0,
                  explorable_cells=17, thesis_total_m2=15.0, wall_time_s=wall)
    fields.update(changes)
    return Evidence(**fields)


IDENT = {"world": "w", "start": "near", "strategy": "s", "robots": 2, "seed": 5, "run_name": "x"}
PROV = {"version": "0", "start_poses": [[0, 0, 0], [1, 0, 0]], "scenario": {}}


def test_metrics_of_a_run_that_reached_the_stop_threshold():
    out = run_record(IDENT, "explored", None, evidence(), PROV)
    assert out["complete"] is True and out["error"] is None
    assert out["exploration_time_s"] == 1.5
    assert out["time_to"] == {"0.5": 1.0, "0.75": 1.5, "0.9": 1.5, "0.95": 2.0, "0.99": None}
    assert set(out["time_to"]) == {f"{th:g}" for th in THRESHOLDS}
    assert out["completeness"] == 0.96
    assert out["explored_area_m2"] == 12.0
    assert out["thesis_explored_ratio"] == pytest.approx(0.8)
    assert out["total_distance_m"] == 8.0 and out["mean_distance_m"] == 4.0
    assert out["distance_m"] == [3.0, 5.0]
    assert out["efficiency_m2_per_m"] == pytest.approx(12.0 / 8.0)
    assert out["thesis_efficiency_m2_per_m"] == pytest.approx(12.0 / 4.0)
    assert out["time_per_area_s_per_m2"] == pytest.approx(1.5 / 12.0)
    assert out["thesis_time_per_ratio_s"] == pytest.approx(1.5 / 0.8)
    assert out["merged_free_m2"] == 10.0 and out["merged_occupied_m2"] == 2.0
    # robot 2's 4 cells are all in robot 1's map with the same value
    assert out["map_overlap"] == {"robot_1": pytest.approx(4 / 12), "robot_2": 1.0,
                                  "merged": pytest.approx(4 / 12)}
    assert out["map_accuracy"] == pytest.approx(11 / 12)  # merged cell 9 is free, occupied in truth
    assert out["explorable_cells"] == 17
    assert out["sim_time_s"] == 2.0 and out["wall_time_s"] == 0.5
    assert out["real_time_factor"] == pytest.approx(4.0)


def test_metrics_of_an_unfinished_or_empty_run():
    out = run_record(IDENT, "stalled", None, evidence(stop_at=0.99, distances=(0.0, 0.0),
                                                      thesis_total_m2=0.0), PROV)
    assert out["complete"] is False and out["exploration_time_s"] is None
    assert out["time_per_area_s_per_m2"] == pytest.approx(2.0 / 12.0)  # the run's end time
    assert out["efficiency_m2_per_m"] is None and out["thesis_time_per_ratio_s"] is None
    empty = run_record(IDENT, "error", "boom", evidence(
        trace=Trace(n_robots=1), distances=(), merged=np.full((2, 2), UNKNOWN, np.int8),
        robot_maps=(), truth=np.zeros((2, 2), np.int8), wall=0.0), PROV)
    assert empty["completeness"] == 0.0 and empty["mean_distance_m"] == 0.0
    assert empty["time_per_area_s_per_m2"] is None and empty["real_time_factor"] is None


def test_the_record_holds_identity_outcome_every_metric_and_provenance_in_order():
    out = run_record(IDENT, "explored", None, evidence(), PROV)
    expected = [*IDENTITY, "stop_reason", "complete", "error", *(m.key for m in METRICS),
                *PROVENANCE]
    assert list(out) == expected


def test_an_error_record_has_every_key_of_a_real_run_with_null_metrics():
    real = run_record(IDENT, "explored", None, evidence(), PROV)
    error = error_record(IDENT, "strategy raised", PROV, wall_time_s=0.25)
    assert list(error) == list(real)
    assert error["stop_reason"] == "error" and error["error"] == "strategy raised"
    assert error["time_to"] == dict.fromkeys(real["time_to"])
    assert error["wall_time_s"] == 0.25
    assert all(error[m.key] is None for m in METRICS if m.key not in ("time_to", "wall_time_s"))
    # and its flat columns are a subset of a real run's (no stray names)
    assert set(flat_record(error)) <= set(flat_record(real)) | {"r1_dist_m", "r2_dist_m"}


def test_flat_columns_spread_nested_metrics():
    flat = flat_record(run_record(IDENT, "explored", None, evidence(), PROV))
    assert flat["r1_dist_m"] == 3.0 and flat["r2_dist_m"] == 5.0
    assert flat["time_to_0.75"] == 1.5 and flat["time_to_0.99"] is None
    assert flat["map_overlap_robot_2"] == 1.0 and "map_overlap_merged" in flat
    assert "version" in flat and "scenario" not in flat and "world" not in flat
    assert all(not isinstance(v, dict | list) for v in flat.values())
    for column, _ in TABLE1:
        assert column in flat


def test_the_thesis_lines_column_by_column():
    out = run_record(IDENT, "explored", None, evidence(), PROV)
    record = {**flat_record(out), **{k: out[k] for k in ("world", "start", "seed", "robots")}}
    stats = thesis_stats_line(record).split("\t")
    assert stats == ["w", "near", "5", "1.5", "10", "2", "0.8", "3", "5"]
    overlaps = thesis_overlaps_line(record).split("\t")
    assert overlaps == ["w", "near", "5", f"{4 / 12:g}", "1", f"{4 / 12:g}"]
    # an incomplete run's time is its end time (save.sh); an imported map's world is its stem
    late = {**record, "complete": False, "world": "maps/lab.yaml"}
    assert thesis_stats_line(late).split("\t")[:4] == ["lab", "near", "5", "2"]
