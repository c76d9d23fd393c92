"""metrics: explorable cells, completeness, accuracy, overlap (thesis Appendix C), Trace and
time_to, with hand-computed values (the run's summary metrics: test_record.py)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from mrexplore.evaluation.metrics import (
    Explorable,
    Trace,
    explorable_mask,
    known_cells,
    map_accuracy,
    map_overlap,
    time_to,
)
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN

U, F, W = UNKNOWN, FREE, OCCUPIED  # W: wall


def explorable_by_scipy(truth, starts):
    """Free components (8-connected) holding a start, plus occupied cells 8-adjacent to them."""
    labels, _ = ndimage.label(truth == FREE, structure=np.ones((3, 3)))
    chosen = {labels[r, c] for r, c in starts} - {0}
    reachable = np.isin(labels, list(chosen))
    grown = ndimage.binary_dilation(reachable, structure=np.ones((3, 3)))
    return reachable | (grown & (truth == OCCUPIED))


def test_explorable_mask_hand_worked():
    truth = np.array([
        [W, W, W, W, W, W],
        [W, F, F, W, F, W],
        [W, F, F, W, F, W],
        [W, W, W, W, W, W],
        [W, W, W, W, W, U],
    ], dtype=np.int8)
    mask = explorable_mask(truth, [(1, 1)])
    # the left room (4 free cells) and the 12 walls around it; not the right room, not row 4
    expected = np.zeros(truth.shape, dtype=bool)
    expected[0:4, 0:4] = True
    np.testing.assert_array_equal(mask, expected)
    both = explorable_mask(truth, [(1, 1), (2, 4)])
    assert both[1, 4] and both[0, 5] and not both[4, 5] and not both[4, 0]
    # a start in a wall explores nothing
    assert not explorable_mask(truth, [(0, 0)]).any()


@pytest.mark.parametrize("seed", range(6))
def test_explorable_mask_matches_scipy(seed):
    rng = np.random.default_rng(seed)
    truth = np.array([U, F, W], dtype=np.int8)[rng.choice(3, (25, 30), p=[0.1, 0.55, 0.35])]
    starts = [tuple(int(v) for v in rng.integers(0, (25, 30))) for _ in range(3)]
    expected = explorable_by_scipy(truth, starts)
    np.testing.assert_array_equal(explorable_mask(truth, starts), expected)


def test_explorable_counts_correct_cells_and_completeness():
    truth = np.array([[W, F, F, W]], dtype=np.int8)
    explorable = Explorable.of(truth, [(0, 1)])
    assert explorable.count == 4
    assert explorable.index.tolist() == [0, 1, 2, 3]
    merged = np.array([[W, F, W, U]], dtype=np.int8)
    # right: (0,0) occupied and (0,1) free; wrong: (0,2); unknown: (0,3)
    assert explorable.correct(merged) == 2
    assert explorable.completeness(merged) == 0.5
    nothing = Explorable.of(truth, [(0, 0)])
    assert nothing.count == 0 and nothing.completeness(merged) == 0.0


def test_map_accuracy():
    truth = np.array([[W, F, F, U]], dtype=np.int8)
    merged = np.array([[W, W, F, F]], dtype=np.int8)
    # known in both: the first three cells; right: 2 of them
    assert map_accuracy(merged, truth) == pytest.approx(2 / 3)
    assert map_accuracy(np.full((1, 4), U, dtype=np.int8), truth) == 0.0
    assert known_cells(merged) == 4


def test_map_overlap_on_tiny_maps():
    a = np.array([[F, F, W],
                  [U, W, U]], dtype=np.int8)
    b = np.array([[F, W, W],
                  [F, W, U]], dtype=np.int8)
    merged = np.maximum(a, b)  # [[F, W, W], [F, W, U]]
    # agreeing known cells: (0,0) F=F, (0,2) W=W, (1,1) W=W -> 3; (0,1) F!=W; (1,0) only b knows
    # robot 1 knows 4 cells -> 3/4; robot 2 knows 5 cells -> 3/5
    # merged knows 5 cells, 3 of them are agreements -> 3/5
    out = map_overlap([a, b], merged)
    assert out == pytest.approx({"robot_1": 3 / 4, "robot_2": 3 / 5, "merged": 3 / 5})


def test_map_overlap_three_robots_counts_any_pair():
    a = np.array([[F, W, U]], dtype=np.int8)
    b = np.array([[F, F, U]], dtype=np.int8)
    c = np.array([[W, F, W]], dtype=np.int8)
    merged = np.maximum.reduce([a, b, c])  # [[W, W, W]]
    # a: (0,0) agrees with b -> 1 of 2 known; b: (0,0) with a, (0,1) with c -> 2 of 2
    # c: (0,1) with b -> 1 of 3; merged: (0,0) and (0,1) are pair agreements -> 2 of 3
    out = map_overlap([a, b, c], merged)
    assert out == pytest.approx({"robot_1": 1 / 2, "robot_2": 1.0, "robot_3": 1 / 3,
                                 "merged": 2 / 3})


def test_map_overlap_with_empty_or_single_maps():
    empty = np.full((2, 3), U, dtype=np.int8)
    assert map_overlap([empty, empty], empty) == {"robot_1": 0.0, "robot_2": 0.0, "merged": 0.0}
    lone = np.array([[F, W, U]], dtype=np.int8)
    assert map_overlap([lone], lone) == {"robot_1": 0.0, "merged": 0.0}
    # two identical maps overlap everywhere they are known
    assert map_overlap([lone, lone], lone) == {"robot_1": 1.0, "robot_2": 1.0, "merged": 1.0}


def make_trace() -> Trace:
    trace = Trace(n_robots=2)
    for t, c in [(0.0, 0.0), (0.5, 0.3), (1.0, 0.6), (1.5, 0.92), (2.0, 0.96)]:
        trace.add(t, c, 10 * c, c / 2, [(t, 0.0, 0.1), (0.0, t, -0.1)], [t, 2 * t])
    return trace


def test_trace_columns_and_rows():
    trace = make_trace()
    assert trace.columns() == [
        "time_s", "completeness", "explored_area_m2", "thesis_explored_ratio",
        "r1_x", "r1_y", "r1_yaw", "r1_dist_m", "r2_x", "r2_y", "r2_yaw", "r2_dist_m",
    ]
    rows = trace.rows()
    assert len(rows) == 5 and all(len(row) == 12 for row in rows)
    assert rows[2] == pytest.approx([1.0, 0.6, 6.0, 0.3, 1.0, 0.0, 0.1, 1.0, 0.0, 1.0, -0.1, 2.0])


def test_time_to_is_the_first_time_at_or_above_the_threshold():
    trace = make_trace()
    assert time_to(trace, 0.6) == 1.0  # reached exactly
    assert time_to(trace, 0.5) == 1.0
    assert time_to(trace, 0.95) == 2.0
    assert time_to(trace, 0.0) == 0.0
    assert time_to(trace, 0.99) is None
    assert time_to(Trace(n_robots=1), 0.5) is None


@pytest.mark.parametrize("seed", range(12))
def test_correct_part_counts_as_the_pasted_map(seed):
    """The loop's count (the merged map compared where it lies on the truth's grid) equals
    correct() of the merged map pasted onto the truth's grid, unknown where it does not reach:
    merged maps larger, smaller, shifted off either side, or not overlapping at all."""
    from mrexplore.grid import GridSpec
    from mrexplore.robot.merge import overlap, paste

    rng = np.random.default_rng(seed)
    truth = rng.choice(np.array([FREE, OCCUPIED, UNKNOWN], dtype=np.int8), size=(30, 40),
                       p=[0.6, 0.2, 0.2])
    truth[10:20, 10:30] = FREE  # a start region
    explorable = Explorable.of(truth, [(15, 20)])
    spec = GridSpec(rows=30, cols=40, resolution=0.1, origin_x=0.0, origin_y=0.0)
    rows, cols = int(rng.integers(1, 50)), int(rng.integers(1, 60))
    r0, c0 = int(rng.integers(-50, 31)), int(rng.integers(-60, 41))
    merged_spec = GridSpec(rows=rows, cols=cols, resolution=0.1, origin_x=c0 * 0.1,
                           origin_y=r0 * 0.1)
    merged = rng.choice(np.array([FREE, OCCUPIED, UNKNOWN], dtype=np.int8), size=(rows, cols))
    expected = explorable.correct(paste(merged, merged_spec, spec))
    shared = overlap(merged_spec, spec)
    got = 0 if shared is None else explorable.correct_part(merged[shared[1]], *shared[0])
    assert got == expected


def test_correct_part_of_the_truth_itself_is_every_explorable_cell():
    truth = np.full((6, 8), OCCUPIED, dtype=np.int8)
    truth[1:5, 1:7] = FREE
    truth[2, 3] = UNKNOWN  # not explorable: never counted, whatever the map holds there
    explorable = Explorable.of(truth, [(1, 1)])
    everything = (slice(0, 6), slice(0, 8))
    assert explorable.correct_part(truth, *everything) == explorable.count == 47
    wrong = truth.copy()
    wrong[1, 1] = OCCUPIED  # one explorable cell wrong
    wrong[2, 3] = FREE  # a cell that is not explorable: no change
    assert explorable.correct_part(wrong, *everything) == 46
