"""CFE components on hand-made grids; every expected value is worked out by hand in the comments.

Grids are (row, col) with row 0 = south, so "north" is +row and "east" is +col. Sobel values are
taken on |cell|: unknown -1 -> 1, free 0 -> 0, occupied 100 -> 100, with weights 1-2-1.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Point, Pose
from mrexplore.params import ParameterError
from mrexplore.strategies import GoalStatus, Observation, TeamInfo, make_strategy, strategy_params
from mrexplore.strategies.cfe.allocate import (
    Candidate,
    Weights,
    discounts,
    line_cells,
    path_cost,
    path_lengths,
    project_to_border,
    rank,
    target_cells,
)
from mrexplore.strategies.cfe.detect import (
    Centroid,
    centroids_of,
    cluster_frontier_cells,
    detect,
    frontier_cells,
    push_to_unknown,
    sobel,
    sobel_magnitude,
    unknown_neighbours,
)
from mrexplore.strategies.cfe.filter import (
    check_against_maps,
    excluded,
    gradient_walk,
    merge_centroids,
)
from mrexplore.strategies.cfe.strategy import (
    CFE,
    THESIS_PRESET,
    CFEParams,
    allocator_weights,
    params_from_ros_yaml,
    ros_int,
)

RES = 0.1


def spec_of(rows: int, cols: int) -> GridSpec:
    return GridSpec(rows=rows, cols=cols, resolution=RES, origin_x=0.0, origin_y=0.0)


def grid(rows: int, cols: int, value: int = UNKNOWN) -> np.ndarray:
    return np.full((rows, cols), value, dtype=np.int8)


# --- detector: Sobel frontier test ------------------------------------------------------------


def test_straight_edge_has_magnitude_4_and_points_to_the_unknown():
    # Columns 0-1 free, 2-4 unknown. At (2, 2): west column = 0+0+0, east column = 1+2*1+1 = 4,
    # so gx = 4; north row = 0+2*1+1 = 3 = south row, so gy = 0. Magnitude 4 -> a frontier
    # (4 <= 4 <= 8); angle atan2(0, 4) = 0, east, toward the unknown.
    g = grid(5, 5)
    g[:, :2] = FREE
    gx, gy = sobel(g)
    assert (int(gx[2, 2]), int(gy[2, 2])) == (4, 0)
    front = frontier_cells(g, sobel_magnitude(g), 4.0, 8.0)
    assert front[2, 2]
    assert not front[2, 3]  # all 9 cells unknown: gx = 4 - 4 = 0, gy = 0
    assert not front[2, 1]  # free cells are never frontier cells
    assert not front[0, 2] and not front[4, 2]  # map border cells are never tested


def test_inner_corner_has_magnitude_6():
    # Free where row <= 1 or col <= 1. At (2, 2): east column SE 0 + 2*E 1 + NE 1 = 3, west 0,
    # gx = 3; north row NW 0 + 2*N 1 + NE 1 = 3, south 0, gy = 3. Magnitude 6 -> frontier;
    # angle atan2(3, 3) = pi/4, north-east into the unknown.
    g = grid(5, 5)
    g[:2, :] = FREE
    g[:, :2] = FREE
    gx, gy = sobel(g)
    assert (int(gx[2, 2]), int(gy[2, 2])) == (3, 3)
    det = detect(g, spec_of(5, 5), frontier_thres=4, upper_thres=8, cluster_rad=5,
                 cluster_size=5, unknown_cell_thres=5)
    assert det.magnitude[2, 2] == 6.0
    assert det.frontier[2, 2]
    assert det.angle[2, 2] == pytest.approx(math.pi / 4)


def test_single_free_neighbour_gives_2_and_is_rejected():
    # Only the west neighbour (2, 1) is free: west column 1 + 2*0 + 1 = 2, east 4, gx = 2;
    # north row 4 = south row 4, gy = 0. Magnitude 2 < 4: not a frontier.
    g = grid(5, 5)
    g[2, 1] = FREE
    assert sobel_magnitude(g)[2, 2] == 2.0
    assert not frontier_cells(g, sobel_magnitude(g), 4.0, 8.0)[2, 2]


def test_cell_beside_a_wall_is_rejected():
    # The straight edge again with an occupied north-west neighbour (3, 1): west column
    # 0 + 2*0 + 100 = 100, gx = 4 - 100 = -96; north row 100 + 2 + 1 = 103, south 3, gy = 100.
    # Magnitude 196 > 8: the cell touches an obstacle and is rejected.
    g = grid(5, 5)
    g[:, :2] = FREE
    g[3, 1] = OCCUPIED
    assert sobel_magnitude(g)[2, 2] == 196.0
    assert not frontier_cells(g, sobel_magnitude(g), 4.0, 8.0)[2, 2]


def test_unknown_neighbours_counts_off_grid_as_unknown():
    g = grid(3, 3, FREE)
    g[1, 2] = UNKNOWN
    count = unknown_neighbours(g)
    assert count[1, 1] == 1  # only (1, 2)
    assert count[0, 0] == 5  # five of its eight neighbours are off the grid
    assert count[0, 1] == 4  # three off the grid + (1, 2)


# --- detector: clustering ---------------------------------------------------------------------


def test_cluster_window_is_v_minus_r_to_v_plus_r_minus_1():
    # cluster_rad 5: the window of a cell at col 10 is cols [5, 15). A cell at col 14 joins it,
    # one at col 15 does not (and col 15's own window [10, 20) finds col 10 already visited).
    near = np.zeros((11, 30), dtype=bool)
    near[5, [10, 14]] = True
    assert [len(c) for c in cluster_frontier_cells(near, 5)] == [2]
    far = np.zeros((11, 30), dtype=bool)
    far[5, [10, 15]] = True
    assert [len(c) for c in cluster_frontier_cells(far, 5)] == [1, 1]


def test_cluster_search_pops_the_last_pushed_cell():
    # Frontier cells on row 5 at cols A=10, B=11, C=14, D=18; cluster_rad 5.
    # Seed A: window [5, 15) finds A, B, C (pushed in column order) -> stack [A, A, B, C];
    # the original then pops C *unexpanded*. B's window [6, 16) finds nothing new (D is at 18),
    # A's again nothing. So {A, B, C} and then {D} alone, although C's window [9, 19) holds D.
    cells = np.zeros((11, 30), dtype=bool)
    cells[5, [10, 11, 14, 18]] = True
    clusters = cluster_frontier_cells(cells, 5)
    assert [sorted(c[:, 1].tolist()) for c in clusters] == [[10, 11, 14], [18]]


def test_only_clusters_larger_than_cluster_size_make_centroids_with_normalised_ig():
    # Three clusters: 12, 6 and 5 cells. cluster_size 5 keeps "more than 5": the 12 and the 6.
    # ig = size / largest = 12/12 = 1 and 6/12 = 0.5.
    # Integer mean: the 12-cell block rows 10-11 x cols 10-15 -> row 126//12 = 10, col 150//12 = 12;
    # the 6 cells at row 30, cols 10-15 -> (30, 75//6 = 12).
    cells = np.zeros((40, 40), dtype=bool)
    cells[10:12, 10:16] = True
    cells[30, 10:16] = True
    cells[20, 30:35] = True
    clusters = cluster_frontier_cells(cells, 5)
    assert sorted(len(c) for c in clusters) == [5, 6, 12]
    angle = np.zeros((40, 40))
    unknown = np.full((40, 40), 8)  # everything "unknown": the push stops at once
    spec = spec_of(40, 40)
    out = centroids_of(clusters, angle, unknown, spec, cluster_size=5, unknown_cell_thres=5)
    # sorted by (col, row): (12, 10) then (12, 30)
    assert [(spec.cell_of(c.x, c.y), c.ig) for c in out] == [((10, 12), 1.0), ((30, 12), 0.5)]


def test_centroid_is_pushed_along_the_gradient_until_unknown():
    # Cells (5, 5..7) are known (0 unknown neighbours), (5, 8) has 6 > 5: the walk east
    # (angle 0) stops there. Heading north (pi/2): (6, 5) and (7, 5) known, (8, 5) unknown.
    count = np.zeros((12, 12), dtype=np.int32)
    count[5, 8] = 6
    count[8, 5] = 6
    assert push_to_unknown(count, 5, 5, 0.0, 5) == (5, 8)
    assert push_to_unknown(count, 5, 5, math.pi / 2, 5) == (8, 5)
    # 5 unknown neighbours is not more than 5: walk on, off the east edge -> col 12.
    count[5, 8] = 5
    assert push_to_unknown(count, 5, 5, 0.0, 5) == (5, 12)


def test_detect_pushes_a_corridor_centroid_into_the_unknown():
    # A free strip rows 0-9 x cols 0-9 in an unknown 20 x 20 map. The north edge (row 10,
    # cols 1..8 not next to the strip's corners) has magnitude 4, gradient north (pi/2);
    # the east edge likewise, gradient east. The whole L-shaped band is one cluster (its cells are
    # within 5 of each other along the band); its mean lies inside the free strip and the push
    # walks along the mean gradient until a cell has more than 5 unknown neighbours.
    g = grid(20, 20)
    g[:10, :10] = FREE
    det = detect(g, spec_of(20, 20), frontier_thres=4, upper_thres=8, cluster_rad=5,
                 cluster_size=5, unknown_cell_thres=5)
    assert det.frontier[10, 4] and det.angle[10, 4] == pytest.approx(math.pi / 2)
    assert det.frontier[4, 10] and det.angle[4, 10] == pytest.approx(0.0)
    assert len(det.centroids) == 1
    row, col = spec_of(20, 20).cell_of(det.centroids[0].x, det.centroids[0].y)
    assert det.unknown_count[row, col] > 5  # it ended in the unknown
    assert det.centroids[0].ig == 1.0


# --- filter -----------------------------------------------------------------------------------


def test_gradient_walk_drops_a_centroid_near_an_obstacle():
    # Robot map: free around (5, 5), an occupied cell at (5, 7). Walking east from (5, 5):
    # step 1 is (5, 6), whose east neighbour is the wall: magnitude >= 100 > 8 -> dropped.
    m = grid(11, 11, FREE)
    m[5, 7] = OCCUPIED
    assert gradient_walk(sobel_magnitude(m), 5, 5, 0.0, 3, 8.0) is None
    spec = spec_of(11, 11)
    x, y = spec.point_of(5, 5)
    kept, dropped = check_against_maps([Centroid(x, y, 1.0, 0.0)], [m], spec, walk_steps=3,
                                       frontier_thres=4, upper_thres=8, unknown_thres=2)
    assert kept == [] and dropped[0][1:] == (0, "walk")


def test_gradient_walk_shift_uses_the_last_rise_with_the_backward_sign():
    # Hand magnitudes: zero except 4 at the second forward step (5, 7). Forward: step 1 -> 0
    # (no rise), step 2 -> 4 > 0 (rise, best = 2), step 3 -> 0. Back from (5, 5): 0, 0, 0 (no rise).
    # The original moves the tested cell by trunc(-best * cos 0) = -2 columns: (5, 3).
    mag = np.zeros((11, 11))
    mag[5, 7] = 4.0
    assert gradient_walk(mag, 5, 5, 0.0, 3, 8.0) == (5, 3)
    # No rise at all: best = 0, no shift.
    assert gradient_walk(np.zeros((11, 11)), 5, 5, 0.0, 3, 8.0) == (5, 5)


def test_exclude_thresholds():
    mag = np.zeros((5, 5))
    count = np.zeros((5, 5), dtype=np.int32)
    count[2, 2] = 2  # 2 unknown neighbours <= unknown_thres 2: explored -> excluded
    assert excluded(mag, count, 2, 2, 4.0, 8.0, 2)
    count[2, 2] = 3  # 3 > 2: still unknown -> kept
    assert not excluded(mag, count, 2, 2, 4.0, 8.0, 2)
    count[2, 2] = 0
    mag[2, 2] = 4.0  # still a frontier (>= 4) -> kept whatever the neighbours
    assert not excluded(mag, count, 2, 2, 4.0, 8.0, 2)
    mag[2, 2] = 9.0  # next to an obstacle (> 8) -> excluded
    assert excluded(mag, count, 2, 2, 4.0, 8.0, 2)
    assert not excluded(mag, count, 0, 2, 4.0, 8.0, 2)  # a border cell is kept


def test_centroid_already_seen_in_another_robots_map_is_filtered():
    # Robot 0 has not seen the area (all unknown: 8 unknown neighbours > 2, magnitude 0 inside
    # the unknown) -> kept by map 0. Robot 1 has it all free: magnitude 0 < 4 and 0 unknown
    # neighbours <= 2 -> robot 1 explored it: dropped by map 1.
    spec = spec_of(11, 11)
    x, y = spec.point_of(5, 5)
    c = Centroid(x, y, 1.0, 0.0)
    unseen, seen = grid(11, 11), grid(11, 11, FREE)
    kept, dropped = check_against_maps([c], [unseen, seen], spec, walk_steps=3, frontier_thres=4,
                                       upper_thres=8, unknown_thres=2)
    assert kept == [] and dropped == [(c, 1, "exclude")]
    kept, _ = check_against_maps([c], [unseen, unseen], spec, walk_steps=3, frontier_thres=4,
                                 upper_thres=8, unknown_thres=2)
    assert kept == [c]


def test_metric_clustering_by_distance_and_gradient():
    # A(0, 0, g 0) and B(0.8, 0, g 0.3): 0.8 m <= 1 and 0.3 rad <= 0.5 -> merged into the means
    # x 0.4, y 0, ig (1 + 0.5)/2 = 0.75, grad 0.15. C(0, 1.5) is 1.5 m from A and 1.7 m from B:
    # alone. D(0.5, 0.5, g 1.0) is close to A and B but 1.0 / 0.7 rad apart: alone.
    a = Centroid(0.0, 0.0, 1.0, 0.0)
    b = Centroid(0.8, 0.0, 0.5, 0.3)
    c = Centroid(0.0, 1.5, 0.2, 0.0)
    d = Centroid(0.5, 0.5, 0.4, 1.0)
    out = merge_centroids([d, c, b, a], 1.0, 0.5)
    # seeds in (x, y) order: A (0, 0), C (0, 1.5), D (0.5, 0.5); B joins A
    assert out[0] == pytest.approx(Centroid(0.4, 0.0, 0.75, 0.15))
    assert out[1:] == [c, d]


def test_metric_clustering_chain_is_broken_by_the_search_quirk():
    # A(0), B(0.9), C(1.8) on a line, rad 1: A finds only B, pushes it and pops it unexpanded,
    # so C (0.9 from B, 1.8 from A) is not linked: {A, B} -> x 0.45, and {C}.
    a, b, c = (Centroid(x, 0.0, 1.0, 0.0) for x in (0.0, 0.9, 1.8))
    assert [m.x for m in merge_centroids([a, b, c], 1.0, 0.5)] == pytest.approx([0.45, 1.8])
    # With two finds the first one is expanded: A finds B(0.5) and E(0.6); E is popped,
    # B is expanded and finds D(1.4) (0.9 from B, 1.4 from A): one cluster, mean x 0.625.
    b, e, d = (Centroid(x, 0.0, 1.0, 0.0) for x in (0.5, 0.6, 1.4))
    assert [m.x for m in merge_centroids([a, b, e, d], 1.0, 0.5)] == pytest.approx([0.625])


def test_identical_centroids_from_several_detectors_collapse():
    a = Centroid(1.0, 2.0, 0.5, 0.1)
    assert merge_centroids([a, a, a], 1.0, 0.5) == [a]


# --- allocator --------------------------------------------------------------------------------

WEIGHTS = Weights(obs_mult=7.0, oob_mult=2.0, c_weight=3.0, d_weight=1.5, i_weight=0.4,
                  radius=8.0, damping=2.0, diag=141.0)


def test_line_cells_steps_one_cell_at_a_time():
    rows, cols = line_cells(2, 2, 2, 7)
    assert rows.tolist() == [2] * 6 and cols.tolist() == [2, 3, 4, 5, 6, 7]
    rows, cols = line_cells(0, 0, 3, 3)
    assert list(zip(rows.tolist(), cols.tolist(), strict=True)) == [(0, 0), (1, 1), (2, 2), (3, 3)]


def test_cost_of_a_straight_path_with_k_free_and_m_unknown_cells():
    # 100 x 100 grid (diagonal sqrt(2) * 100 = 141.42 -> 141 cells as the C++ int). Robot at
    # (50, 10), target (50, 20): ten unit steps entering cols 11..20. Cols 11-16 free (k = 6),
    # cols 17-20 unknown (m = 4). cost = (6 + 7 * 4) / 141 = 34 / 141.
    g = grid(100, 100)
    g[50, 10:17] = FREE
    free, nonfree, oob = path_lengths(g, (50, 10), (50, 20))
    assert (free, nonfree, oob) == (6.0, 4.0, 0.0)
    assert path_cost(free, nonfree, oob, WEIGHTS) == pytest.approx(34 / 141)
    # On a free row, an occupied cell counts as non-free too, and a start off the grid gives
    # out-of-map steps: from col -3 to col 12 the steps enter cols -2, -1 (off the map: 2),
    # cols 0..12 (13 cells: 12 free, col 12 occupied: 1).
    row = grid(100, 100, FREE)
    row[50, 12] = OCCUPIED
    assert path_lengths(row, (50, -3), (50, 12)) == (12.0, 1.0, 2.0)
    # Long paths are capped at 1.
    assert path_cost(100.0, 100.0, 0.0, WEIGHTS) == 1.0


def test_diagonal_steps_count_sqrt2():
    g = grid(10, 10, FREE)
    free, nonfree, oob = path_lengths(g, (0, 0), (3, 3))
    assert (free, nonfree, oob) == (pytest.approx(3 * math.sqrt(2)), 0.0, 0.0)


def test_teammate_goal_lowers_utility_by_the_blended_amount():
    # Target cell (50, 60) -> centre (6.05, 5.05). A teammate's goal 2 m east of it:
    # gd = 1 - 2/8 = 0.75 (R = 8: the yaml's 7.5 read into an int). The teammate's pose is far
    # (> R) so pd = 0 and d = 0.75; utility drops by d_weight * 0.75 = 1.5 * 0.75 = 1.125.
    spec = spec_of(100, 100)
    g = grid(100, 100, FREE)
    me = Pose(1.05, 5.05)
    far = Pose(9.05, 14.05)
    x, y = spec.point_of(50, 60)
    alone = rank({(60, 50): 1.0}, g, spec, me, [], [far], WEIGHTS)[0]
    near_goal = rank({(60, 50): 1.0}, g, spec, me, [Point(x + 2.0, y)], [far], WEIGHTS)[0]
    assert (alone.goal_discount, near_goal.goal_discount) == (0.0, pytest.approx(0.75))
    assert alone.utility - near_goal.utility == pytest.approx(1.125)
    # Two goals 2 m and 4 m away blend: 0.75 + (1 - 0.75)(1 - 4/8) = 0.875.
    gd, pd, d = discounts(Point(0, 0), me, [Point(2, 0), Point(0, 4)], [], 8.0, 2.0)
    assert (gd, pd, d) == (pytest.approx(0.875), 0.0, pytest.approx(0.875))
    # A goal exactly at R does not count (strictly within).
    assert discounts(Point(0, 0), me, [Point(8, 0)], [], 8.0, 2.0)[0] == 0.0


def test_pose_discount_is_damped_by_the_teammates_distance_to_me():
    # Teammate pose 4 m from the target: term 1 - 4/8 = 0.5. It stands 1 m from me: w = 1/2
    # (damping R/4 = 8 // 4 = 2 m) -> pd = 0.25. Standing 3 m from me: w = min(1, 3/2) = 1 -> 0.5.
    target = Point(0.0, 0.0)
    mate = Pose(4.0, 0.0)
    assert discounts(target, Pose(5.0, 0.0), [], [mate], 8.0, 2.0)[1] == pytest.approx(0.25)
    assert discounts(target, Pose(4.0, 3.0), [], [mate], 8.0, 2.0)[1] == pytest.approx(0.5)
    # Combined with a goal discount 0.75: d = 0.75 + (1 - 0.75) * 0.25 = 0.8125.
    _, _, d = discounts(target, Pose(5.0, 0.0), [Point(2.0, 0.0)], [mate], 8.0, 2.0)
    assert d == pytest.approx(0.8125)


def test_utility_ordering():
    # Robot at (50, 50) on a free map. Target A (50, 55): cost 5/141, ig 0.2:
    # u = -3 * 5/141 + 0.4 * 0.2 = -0.02638. Target B (50, 90): cost 40/141, ig 1.0:
    # u = -3 * 40/141 + 0.4 = -0.45106. A ranks first; raising i_weight to 2 flips it
    # (A: -0.1064 + 0.4 = 0.2936, B: -0.8511 + 2 = 1.1489).
    spec = spec_of(100, 100)
    g = grid(100, 100, FREE)
    me = Pose(*spec.point_of(50, 50))
    targets = {(55, 50): 0.2, (90, 50): 1.0}
    ranked = rank(targets, g, spec, me, [], [], WEIGHTS)
    assert [(c.col, round(c.utility, 5)) for c in ranked] == [(55, -0.02638), (90, -0.45106)]
    greedy = WEIGHTS._replace(i_weight=2.0)
    assert [c.col for c in rank(targets, g, spec, me, [], [], greedy)] == [90, 55]


def test_projection_of_off_map_centroids_onto_the_border():
    # 10 x 10 grid, robot at (5, 2). East of the map on the same row -> last column.
    assert project_to_border(5, 14, 5, 2, 10, 10) == (5, 9)
    # Straight north of the robot, beyond the top -> top row (the original's ternary would also
    # give the top row here; straight south it would wrongly give the top row, we give row 0).
    assert project_to_border(12, 2, 5, 2, 10, 10) == (9, 2)
    assert project_to_border(-3, 2, 5, 2, 10, 10) == (0, 2)
    # Diagonal: from (5, 2) toward (13, 10) (slope 1): the line crosses row 9 at col 6.
    assert project_to_border(13, 10, 5, 2, 10, 10) == (9, 6)


def test_allocator_keeps_only_centroids_still_frontier_or_unknown_on_the_merged_map():
    spec = spec_of(20, 20)
    merged = grid(20, 20, FREE)
    merged[:, 12:] = UNKNOWN  # frontier cells on col 12 (magnitude 4)
    det = detect(merged, spec, frontier_thres=4, upper_thres=8, cluster_rad=5, cluster_size=5,
                 unknown_cell_thres=5)
    known = Centroid(*spec.point_of(10, 4), 0.5, 0.0)  # inside the free area: dropped
    edge = Centroid(*spec.point_of(10, 12), 0.7, 0.0)  # on the frontier: kept
    deep = Centroid(*spec.point_of(10, 16), 0.9, 0.0)  # unknown (8 unknown neighbours): kept
    outside = Centroid(*spec.point_of(10, 25), 0.3, 0.0)  # off the map: projected to col 19
    out = target_cells([known, edge, deep, outside], spec, (10, 2), det.magnitude,
                       det.unknown_count, validate=True, frontier_thres=4, upper_thres=8,
                       unknown_cell_thres=5)
    assert out == {(12, 10): 0.7, (16, 10): 0.9, (19, 10): 0.3}


def test_int_params_reproduce_the_cpp_fields():
    assert ros_int(7.5) == 8 and ros_int(7.4) == 7 and ros_int(10.0) == 10
    spec = GridSpec(rows=250, cols=150, resolution=0.1, origin_x=-7.5, origin_y=-12.5)
    w = allocator_weights(CFEParams(), spec)
    assert (w.radius, w.damping, w.diag) == (8.0, 2.0, 291.0)  # sqrt(150^2 + 250^2) = 291.55
    thesis = allocator_weights(CFEParams(info_rad=10.0), spec)
    assert (thesis.radius, thesis.damping) == (10.0, 2.0)  # 10 / 4 in integer division
    plain = allocator_weights(CFEParams(ros_int_params=False), spec)
    assert (plain.radius, plain.damping) == (7.5, 1.875)
    assert plain.diag == pytest.approx(math.hypot(150, 250))


# --- goal management on scripted observations -------------------------------------------------


def scripted_cfe(monkeypatch, n: int = 3, **overrides) -> tuple[CFE, GridSpec]:
    """A CFE whose ranking at decision t for any robot is [X_t, Y_t] (x = t, y = 1 or 2)."""
    spec = spec_of(60, 60)
    # goal management is logged as changes: only changed goals are returned here
    cfe = CFE(CFEParams(**{"resend_goals": False, "startup_delay": 0.0, **overrides}))
    cfe.reset(TeamInfo(n, tuple(Pose(1.0 + i, 1.0) for i in range(n)), spec.resolution, 0.18, 50.0, 0.5),
              np.random.default_rng(0))

    def ranking(i, obs, detection):
        t = cfe._decision
        return [candidate(float(t), 1.0), candidate(float(t), 2.0)]

    monkeypatch.setattr(cfe, "_ranking", ranking)
    return cfe, spec


def candidate(x: float, y: float) -> Candidate:
    return Candidate(0, 0, x, y, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def observation(spec: GridSpec, t: int, poses, goals) -> Observation:
    maps = grid(spec.rows, spec.cols)
    return Observation(time=float(t), merged=maps, robot_maps=(maps,) * len(poses),
                       poses=tuple(poses), goals=tuple(goals),
                       statuses=(GoalStatus.ACTIVE,) * len(poses), spec=spec, map_stamp=t)


def drive(cfe: CFE, spec: GridSpec, ticks: int, poses_of=None):
    """Run ``ticks`` decisions, applying returned goals like the simulator; log the changes."""
    n = cfe._team.n_robots
    goals: list[Point | None] = [None] * n
    log = []
    for t in range(1, ticks + 1):
        poses = poses_of(t) if poses_of else [Pose(1.0 + i, 1.0) for i in range(n)]
        changes = cfe.decide(observation(spec, t, poses, goals))
        for i, goal in changes.items():
            goals[i] = goal
            log.append((t, i, goal))
    return log


def test_goal_horizon_stuck_check_and_staggered_start(monkeypatch):
    # Robots never move. Robot 0 starts at decision 1 (needs 0 teammate goals), robot 1 at 2
    # (robot 0's goal seen), robot 2 at 3. Each takes a goal at its first iteration, then when its
    # counter reaches 4: robot 0 at 4, 8, 12; robot 1 at 5, 9; robot 2 at 6, 10.
    # Stuck check: first at the first iteration (passes, the window starts at 1000 m), then
    # every 5 iterations with 0 m moved -> recovery: no re-ranking, and the goal is re-selected
    # from the previous iteration's ranking. Robot 0: recovery at 6 and 11 -> [X5, Y5] (not
    # popped at 5) gives X5, [X10, Y10] gives X10. Robot 1 (iterations counted from 2):
    # recovery at 7 -> X6, 12 -> X11. Robot 2: recovery at 8 -> X7.
    # A selection that yields the goal a robot already has is not returned again.
    cfe, spec = scripted_cfe(monkeypatch)
    log = drive(cfe, spec, 12)
    assert [(t, i, g.x) for t, i, g in log] == [
        (1, 0, 1.0),
        (2, 1, 2.0),
        (3, 2, 3.0),
        (4, 0, 4.0),
        (5, 1, 5.0),
        (6, 0, 5.0), (6, 2, 6.0),
        (7, 1, 6.0),
        (8, 0, 8.0), (8, 2, 7.0),
        (9, 1, 9.0),
        (10, 2, 10.0),
        (11, 0, 10.0),
        (12, 0, 12.0), (12, 1, 11.0),
    ]
    assert all(g.y == 1.0 for _, _, g in log)


def test_recovery_right_after_a_selection_takes_the_next_ranked(monkeypatch):
    # goal_horizon 4, distrate 4 (stuck checks at iterations 1, 5, 9): robot 0 selects X4 at
    # iteration 4, popping it from [X4, Y4]. At 5 it is stuck: no re-ranking, the queue still
    # holds [Y4] -> Y4 (the stuck goal is not blacklisted, the pop just moved on).
    cfe, spec = scripted_cfe(monkeypatch, n=1, distrate=4)
    log = drive(cfe, spec, 5)
    assert [(t, (g.x, g.y)) for t, _, g in log] == [(1, (1.0, 1.0)), (4, (4.0, 1.0)),
                                                    (5, (4.0, 2.0))]


def test_moving_robot_is_not_stuck(monkeypatch):
    # 0.05 m per decision: 0.25 m per 5-decision window > 0.1 -> never in recovery.
    cfe, spec = scripted_cfe(monkeypatch, n=1)
    log = drive(cfe, spec, 12, poses_of=lambda t: [Pose(1.0 + 0.05 * t, 1.0)])
    assert [t for t, _, _ in log] == [1, 4, 8, 12]


def test_without_staggered_start_all_robots_start_together(monkeypatch):
    cfe, spec = scripted_cfe(monkeypatch, staggered_start=False)
    log = drive(cfe, spec, 1)
    assert [(t, i) for t, i, _ in log] == [(1, 0), (1, 1), (1, 2)]


def test_goal_dropped_by_navigation_is_sent_again(monkeypatch):
    # The module keeps its goal (no goal-reached test); if the robot's current goal is gone
    # (None), the same goal is returned again, as the original re-sends it every iteration.
    cfe, spec = scripted_cfe(monkeypatch, n=1)
    pose = [Pose(1.0, 1.0)]
    assert cfe.decide(observation(spec, 1, pose, [None])) == {0: Point(1.0, 1.0)}
    assert cfe.decide(observation(spec, 2, pose, [Point(1.0, 1.0)])) == {}
    assert cfe.decide(observation(spec, 3, pose, [None])) == {0: Point(1.0, 1.0)}


def test_filter_list_fallback_and_last_non_empty_list_kept():
    # Merged map: a free block rows 5-24 x cols 5-24 in a 40 x 40 unknown map -> frontier bands
    # and centroids. Robot maps fully free: every centroid has 0 unknown neighbours there and is
    # excluded -> the filter list is empty and was never non-empty -> own centroids are used.
    spec = spec_of(40, 40)
    merged = grid(40, 40)
    merged[5:25, 5:25] = FREE
    free = grid(40, 40, FREE)
    team = TeamInfo(1, (Pose(1.5, 1.5),), spec.resolution, 0.18, 50.0, 0.5)
    cfe = CFE(CFEParams(startup_delay=0.0, filter_latency=0))  # the list reaches the allocator at once
    cfe.reset(team, np.random.default_rng(0))

    def obs(t, robot_map):
        return Observation(float(t), merged, (robot_map,), (Pose(1.5, 1.5),), (None,),
                           (GoalStatus.NONE,), spec, t)

    first = cfe.decide(obs(1, free))
    assert cfe._assigned == [] and len(first) == 1  # a goal from the robot's own centroids
    cfe.decide(obs(2, merged))  # robot map = merged: centroids survive -> a filter list
    kept = list(cfe._assigned)
    assert kept
    cfe.decide(obs(3, free))  # empty filter result: the last non-empty list stays
    assert cfe._assigned == kept


# --- parameters -------------------------------------------------------------------------------


def test_presets_cfe_and_cfe_thesis():
    repo = strategy_params("cfe")
    assert repo == CFEParams()
    assert (repo.obs_mult, repo.c_weight, repo.d_weight, repo.i_weight) == (7.0, 3.0, 1.5, 0.4)
    assert (repo.cluster_rad_m, repo.info_rad, repo.goal_horizon) == (3.0, 7.5, 4)
    thesis = strategy_params("cfe-thesis")
    assert (thesis.obs_mult, thesis.d_weight, thesis.c_weight, thesis.i_weight) == (
        5.0, 1.0, 1.5, 0.8)
    assert (thesis.cluster_rad_m, thesis.info_rad, thesis.unknown_thres) == (1.0, 10.0, 2)
    assert dict(THESIS_PRESET)["cluster_rad"] == 5
    strategy = make_strategy("cfe-thesis", {"goal_horizon": "6"})
    assert isinstance(strategy, CFE) and strategy.params.goal_horizon == 6
    assert strategy.rate_hz == 0.74  # the observed 1.35 s iteration period


def test_bad_parameter_values_are_refused():
    with pytest.raises(ParameterError, match="goal_horizon"):
        CFE(CFEParams(startup_delay=0.0, goal_horizon=0))
    with pytest.raises(ParameterError, match="did you mean 'obs_mult'"):
        make_strategy("cfe", {"obs_mul": 3})


ROS_YAML = """\
plan_type : "2D"
shared_goal_topic: "/frontier/goal"
scan_topic : "/merged_map"
global_frame : "robot_1/map"
goal_horizon: 4
comm_radius: 900
team_size: 3
search_radius: 6.5
obs_mult: 5
oob_mult: 2
c_weight: 2
d_weight: 1.5
i_weight : 0.4
frontier_threshold: 4
cluster_rad: 5
cluster_rad_m: 1
cluster_size: 5
iter_freq: 1
"""


def test_params_from_ros_yaml_maps_the_original_names(tmp_path):
    path = tmp_path / "2d_frontier_exploration.yaml"
    path.write_text(ROS_YAML)
    params = params_from_ros_yaml(path)
    assert params["info_rad"] == 6.5 and params["frontier_thres"] == 4.0
    assert params["cluster_rad_m"] == 1.0 and params["c_weight"] == 2.0
    assert "team_size" not in params and "plan_type" not in params
    assert strategy_params("cfe", params).obs_mult == 5.0
    nested = tmp_path / "nested.yaml"
    nested.write_text("frontier_common:\n  search_radius: 9\n  info_rad_typo_free: 1\n")
    with pytest.raises(ParameterError, match="info_rad_typo_free"):
        params_from_ros_yaml(nested)


def test_params_from_ros_yaml_refuses_bad_input(tmp_path):
    typo = tmp_path / "typo.yaml"
    typo.write_text("serch_radius: 7.5\n")
    with pytest.raises(ParameterError, match="did you mean 'search_radius'"):
        params_from_ros_yaml(typo)
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("goal_horizon: often\n")
    with pytest.raises(ParameterError, match="goal_horizon"):
        params_from_ros_yaml(wrong)
    with pytest.raises(ParameterError, match="cannot read"):
        params_from_ros_yaml(tmp_path / "missing.yaml")
    listed = tmp_path / "list.yaml"
    listed.write_text("- 1\n- 2\n")
    with pytest.raises(ParameterError, match="mapping"):
        params_from_ros_yaml(listed)


@pytest.mark.parametrize("seed", range(12))
def test_compiled_clustering_equals_the_plain_loop(seed):
    # detect() runs the clustering compiled: on random frontiers (sparse to dense, windows of 1
    # to 6 cells) the same clusters in the same order as the plain clustering loop (the Sobel and
    # unknown-count passes: test_cfe_compiled.py::test_the_detector_maps_equal_their_numpy_rules)
    from reference import cluster_frontier_cells_reference

    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(1, 60)), int(rng.integers(1, 60)))
    frontier = rng.random(shape) < rng.uniform(0.02, 0.6)
    rad = int(rng.integers(1, 7))
    got, want = cluster_frontier_cells(frontier, rad), cluster_frontier_cells_reference(frontier, rad)
    assert len(got) == len(want)
    for a, b in zip(got, want, strict=True):
        np.testing.assert_array_equal(a, b)
