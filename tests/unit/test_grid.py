"""grid: the coordinate rule (row from y, col from x, floor), GridSpec and OccupancyMap."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrexplore.grid import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    GridSpec,
    OccupancyMap,
    empty_grid,
)

SPEC = GridSpec(rows=10, cols=20, resolution=0.1, origin_x=-1.0, origin_y=0.0)


def test_cell_of_uses_row_from_y_and_col_from_x():
    # x = 0.25 is 12.5 cells east of x = -1.0; y = 0.72 is 7.2 cells north of y = 0
    assert SPEC.cell_of(0.25, 0.72) == (7, 12)
    assert SPEC.cell_of(-1.0, 0.0) == (0, 0)
    assert SPEC.cell_of(0.999, 0.05) == (0, 19)


def test_cell_of_floors_points_below_the_origin_to_negative_cells():
    # floor, not truncation: -0.01 m west of the origin is column -1
    assert SPEC.cell_of(-1.01, -0.01) == (-1, -1)
    assert SPEC.cell_of(-1.15, -0.25) == (-3, -2)


def test_cell_of_returns_python_ints_for_scalars_and_int64_arrays_for_arrays():
    row, col = SPEC.cell_of(0.0, 0.5)
    assert type(row) is int and type(col) is int
    rows, cols = SPEC.cell_of(np.array([-1.0, 0.95]), np.array([0.0, 0.99]))
    assert rows.dtype == np.int64 and cols.dtype == np.int64
    assert rows.tolist() == [0, 9] and cols.tolist() == [0, 19]


def test_point_of_is_the_cell_centre():
    assert SPEC.point_of(0, 0) == pytest.approx((-0.95, 0.05))
    assert SPEC.point_of(9, 19) == pytest.approx((0.95, 0.95))
    xs, ys = SPEC.point_of(np.array([0, 9]), np.array([0, 19]))
    np.testing.assert_allclose(xs, [-0.95, 0.95])
    np.testing.assert_allclose(ys, [0.05, 0.95])


def test_contains_cell_and_point_at_the_edges():
    assert SPEC.contains_cell(0, 0) and SPEC.contains_cell(9, 19)
    assert not SPEC.contains_cell(10, 0) and not SPEC.contains_cell(0, 20)
    assert not SPEC.contains_cell(-1, 0) and not SPEC.contains_cell(0, -1)
    np.testing.assert_array_equal(SPEC.contains_cell(np.array([0, 10, -1]), np.array([0, 0, 3])),
                                  [True, False, False])
    # the lower-left edge belongs to the grid, the upper-right edge does not
    assert SPEC.contains_point(-1.0, 0.0)
    assert not SPEC.contains_point(1.0, 0.5)
    assert not SPEC.contains_point(0.0, 1.0)
    assert not SPEC.contains_point(-1.0001, 0.5)


def test_shape_size_and_bounds():
    assert SPEC.shape == (10, 20)
    assert SPEC.width_m == pytest.approx(2.0) and SPEC.height_m == pytest.approx(1.0)
    assert SPEC.bounds == pytest.approx((-1.0, 1.0, 0.0, 1.0))


specs = st.builds(
    GridSpec,
    rows=st.integers(1, 200),
    cols=st.integers(1, 200),
    resolution=st.sampled_from([0.05, 0.1, 0.25, 1.0, 0.3]),
    origin_x=st.floats(-50, 50, allow_nan=False),
    origin_y=st.floats(-50, 50, allow_nan=False),
)


@settings(max_examples=100, deadline=None)
@given(spec=specs, data=st.data())
def test_cell_of_point_of_round_trips(spec, data):
    row = data.draw(st.integers(0, spec.rows - 1))
    col = data.draw(st.integers(0, spec.cols - 1))
    x, y = spec.point_of(row, col)
    assert spec.cell_of(x, y) == (row, col)
    assert spec.contains_point(x, y)


@settings(max_examples=100, deadline=None)
@given(spec=specs, fx=st.floats(0.01, 0.99), fy=st.floats(0.01, 0.99), data=st.data())
def test_every_point_of_a_cell_square_maps_to_that_cell(spec, fx, fy, data):
    row = data.draw(st.integers(0, spec.rows - 1))
    col = data.draw(st.integers(0, spec.cols - 1))
    x = spec.origin_x + (col + fx) * spec.resolution
    y = spec.origin_y + (row + fy) * spec.resolution
    assert spec.cell_of(x, y) == (row, col)


def test_occupancy_map_checks_shape_and_measures_areas():
    data = np.array([[UNKNOWN, FREE, FREE], [OCCUPIED, FREE, UNKNOWN]], dtype=np.int8)
    spec = GridSpec(rows=2, cols=3, resolution=0.5, origin_x=0.0, origin_y=0.0)
    grid = OccupancyMap(data, spec)
    assert grid.resolution == 0.5
    assert grid.known_area_m2() == pytest.approx(4 * 0.25)
    assert grid.free_area_m2() == pytest.approx(3 * 0.25)
    assert grid.occupied_area_m2() == pytest.approx(1 * 0.25)
    with pytest.raises(ValueError, match="does not match"):
        OccupancyMap(data.T.copy(), spec)


def test_empty_grid_is_int8_unknown_by_default():
    grid = empty_grid(SPEC)
    assert grid.dtype == np.int8 and grid.shape == SPEC.shape
    assert (grid == UNKNOWN).all()
    assert (empty_grid(SPEC, FREE) == FREE).all()
