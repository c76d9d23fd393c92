"""merge: lookup tables, the Merger with identity and general rigid transforms, merge_maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Pose
from mrexplore.robot.merge import IDENTITY, Merger, lookup_indices, merge_maps

VALUES = np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8)


def random_map(rng, shape) -> np.ndarray:
    return VALUES[rng.integers(0, 3, shape)]


def inverse(t: Pose) -> Pose:
    """T^-1 of the rigid transform ``p -> R(yaw) p + (x, y)``."""
    c, s = math.cos(t.yaw), math.sin(t.yaw)
    return Pose(-(c * t.x + s * t.y), -(-s * t.x + c * t.y), -t.yaw)


def merge_by_loops(maps, specs, transforms, out):
    """Each merged cell centre taken into each map through T^-1; the largest value found."""
    merged = np.full(out.shape, UNKNOWN, dtype=np.int8)
    for grid, spec, t in zip(maps, specs, transforms, strict=True):
        c, s = math.cos(t.yaw), math.sin(t.yaw)
        for row in range(out.rows):
            for col in range(out.cols):
                gx, gy = out.point_of(row, col)
                mx = c * (gx - t.x) + s * (gy - t.y)
                my = -s * (gx - t.x) + c * (gy - t.y)
                r, q = spec.cell_of(mx, my)
                if 0 <= r < spec.rows and 0 <= q < spec.cols:
                    merged[row, col] = max(merged[row, col], grid[r, q])
    return merged


SPEC = GridSpec(rows=12, cols=9, resolution=0.1, origin_x=-0.4, origin_y=-0.6)


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_identity_merge_is_the_cell_wise_maximum(n):
    rng = np.random.default_rng(n)
    maps = [random_map(rng, SPEC.shape) for _ in range(n)]
    merged = merge_maps(maps, [SPEC] * n, [IDENTITY] * n, SPEC)
    assert merged.dtype == np.int8
    np.testing.assert_array_equal(merged, np.maximum.reduce(maps))
    assert Merger(SPEC, [SPEC] * n, [IDENTITY] * n).identity


def test_identity_merge_returns_a_new_array():
    grid = random_map(np.random.default_rng(0), SPEC.shape)
    merged = merge_maps([grid], [SPEC], [IDENTITY], SPEC)
    merged[:] = OCCUPIED
    assert (grid != OCCUPIED).any()


def test_merge_rule_occupied_over_free_over_unknown():
    a = np.array([[UNKNOWN, UNKNOWN, FREE, FREE, OCCUPIED]], dtype=np.int8)
    b = np.array([[UNKNOWN, FREE, OCCUPIED, FREE, FREE]], dtype=np.int8)
    spec = GridSpec(rows=1, cols=5, resolution=0.1, origin_x=0.0, origin_y=0.0)
    expected = [[UNKNOWN, FREE, OCCUPIED, FREE, OCCUPIED]]
    assert merge_maps([a, b], [spec] * 2, [IDENTITY] * 2, spec).tolist() == expected
    # the same through the general (table) path: an out grid one cell wider
    wide = GridSpec(rows=1, cols=6, resolution=0.1, origin_x=0.0, origin_y=0.0)
    general = Merger(wide, [spec] * 2, [IDENTITY] * 2)
    assert not general.identity
    assert general.merge([a, b]).tolist() == [expected[0] + [UNKNOWN]]


@pytest.mark.parametrize("transform", [
    Pose(0.3, -0.2, 0.0),
    Pose(0.0, 0.0, math.pi / 2),
    Pose(0.05, 0.13, 0.7),
    Pose(-1.234, 0.5, -2.9),
    Pose(0.2, 0.2, math.pi),
])
def test_general_merge_matches_per_cell_loops(transform):
    rng = np.random.default_rng(7)
    a, b = random_map(rng, SPEC.shape), random_map(rng, (7, 11))
    spec_b = GridSpec(rows=7, cols=11, resolution=0.1, origin_x=0.1, origin_y=-0.2)
    out = GridSpec(rows=30, cols=28, resolution=0.1, origin_x=-1.5, origin_y=-1.4)
    transforms = [IDENTITY, transform]
    merged = merge_maps([a, b], [SPEC, spec_b], transforms, out)
    np.testing.assert_array_equal(merged, merge_by_loops([a, b], [SPEC, spec_b], transforms, out))


def test_lookup_indices_for_a_whole_cell_translation():
    src = GridSpec(rows=3, cols=4, resolution=0.5, origin_x=0.0, origin_y=0.0)
    out = GridSpec(rows=5, cols=6, resolution=0.5, origin_x=0.0, origin_y=0.0)
    # the map frame sits 1 m east and 0.5 m north: out (r, c) shows src (r - 1, c - 2)
    flat, inside = lookup_indices(out, src, Pose(1.0, 0.5, 0.0))
    assert flat.shape == inside.shape == out.shape
    for r in range(out.rows):
        for c in range(out.cols):
            hit = 0 <= r - 1 < src.rows and 0 <= c - 2 < src.cols
            assert inside[r, c] == hit
            if hit:
                assert flat[r, c] == (r - 1) * src.cols + (c - 2)


def test_quarter_turn_rotates_the_map():
    # a 4x4 map centred on the origin turned by +90 degrees: merged (r, c) is source (3 - c, r)
    spec = GridSpec(rows=4, cols=4, resolution=1.0, origin_x=-2.0, origin_y=-2.0)
    grid = random_map(np.random.default_rng(3), spec.shape)
    merged = merge_maps([grid], [spec], [Pose(0.0, 0.0, math.pi / 2)], spec)
    expected = np.array([[grid[3 - c, r] for c in range(4)] for r in range(4)], dtype=np.int8)
    np.testing.assert_array_equal(merged, expected)
    # row 0 is the southern edge, so a counter-clockwise turn in the world is a clockwise
    # turn of the array as printed
    np.testing.assert_array_equal(merged, np.rot90(grid, k=-1))


SRC = GridSpec(rows=10, cols=13, resolution=0.1, origin_x=-0.5, origin_y=-0.3)
BIG = GridSpec(rows=60, cols=60, resolution=0.1, origin_x=-3.0, origin_y=-3.0)


@settings(max_examples=60, deadline=None)
@given(quarter=st.integers(0, 3), dr=st.integers(-8, 8), dc=st.integers(-8, 8),
       seed=st.integers(0, 2**32 - 1))
def test_grid_aligned_transform_and_its_inverse_round_trip_exactly(quarter, dr, dc, seed):
    # cell centres of SRC and BIG lie at (i + 0.5) * 0.1 m; quarter turns about the origin and
    # whole-cell shifts map such points onto such points, so nothing is resampled
    grid = random_map(np.random.default_rng(seed), SRC.shape)
    forward = Pose(dc * 0.1 + 0.5, dr * 0.1 + 0.3, quarter * math.pi / 2)
    there = merge_maps([grid], [SRC], [forward], BIG)
    assert np.count_nonzero(there != UNKNOWN) == np.count_nonzero(grid != UNKNOWN)
    back = merge_maps([there], [BIG], [inverse(forward)], SRC)
    np.testing.assert_array_equal(back, grid)


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-1.0, 1.0), y=st.floats(-1.0, 1.0), yaw=st.floats(-math.pi, math.pi),
       seed=st.integers(0, 2**32 - 1))
def test_rigid_transform_and_its_inverse_round_trip_up_to_one_cell(x, y, yaw, seed):
    # nearest-cell resampling twice moves each value by less than one cell: every interior
    # cell comes back with a value of its own 3x3 neighbourhood; a map of constant value
    # comes back unchanged away from its border
    rng = np.random.default_rng(seed)
    grid = random_map(rng, SRC.shape)
    forward = Pose(x, y, yaw)
    back = merge_maps([merge_maps([grid], [SRC], [forward], BIG)], [BIG], [inverse(forward)], SRC)
    for r in range(1, SRC.rows - 1):
        for c in range(1, SRC.cols - 1):
            assert back[r, c] in grid[r - 1:r + 2, c - 1:c + 2]
    flat = np.full(SRC.shape, OCCUPIED, dtype=np.int8)
    back = merge_maps([merge_maps([flat], [SRC], [forward], BIG)], [BIG], [inverse(forward)], SRC)
    assert (back[1:-1, 1:-1] == OCCUPIED).all()


def test_merger_tables_are_built_once_and_reused_across_merges(monkeypatch):
    from mrexplore.robot import merge

    calls = []
    real = merge.lookup_indices
    monkeypatch.setattr(merge, "lookup_indices", lambda *a: calls.append(a) or real(*a))
    transforms = [IDENTITY, Pose(0.3, 0.1, 0.4)]
    merger = Merger(BIG, [SRC, SRC], transforms)
    assert len(calls) == 2  # one table per input map, at construction
    rng = np.random.default_rng(5)
    for _ in range(3):
        maps = [random_map(rng, SRC.shape) for _ in range(2)]
        np.testing.assert_array_equal(merger.merge(maps),
                                      merge_by_loops(maps, [SRC, SRC], transforms, BIG))
    assert len(calls) == 2  # no table rebuilt by a merge
