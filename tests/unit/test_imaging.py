"""imaging: the compiled distance transform and labelling, and dilation / sliding windows, against
scipy.ndimage on many seeded random masks (empty, full, single rows and columns included)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from mrexplore.imaging import dilate8, distance_to, label8, sliding_any

EIGHT = np.ones((3, 3), dtype=bool)
SHAPES = [(1, 1), (1, 17), (23, 1), (2, 2), (7, 9), (31, 18), (64, 64), (5, 120)]
DENSITIES = [0.0, 0.002, 0.05, 0.3, 0.7, 0.97, 1.0]


def random_masks(shape):
    """Seeded random masks of ``shape`` over DENSITIES (three seeds each)."""
    seed = SHAPES.index(shape) * 100
    return [np.random.default_rng(seed + k).random(shape) < density
            for k, density in enumerate(d for d in DENSITIES for _ in range(3))]


def structured_masks():
    lone = np.zeros((40, 30), dtype=bool)
    lone[39, 0] = True  # a single feature in a corner: most columns have none
    stripes = np.zeros((12, 12), dtype=bool)
    stripes[::3, :] = True
    diagonal = np.eye(15, dtype=bool)  # one 8-connected component, fifteen 4-connected ones
    checker = (np.indices((9, 11)).sum(axis=0) % 2).astype(bool)
    return [lone, stripes, diagonal, checker]


GROUPS = {f"{r}x{c}": random_masks((r, c)) for r, c in SHAPES}
GROUPS["structured"] = structured_masks()


@pytest.mark.parametrize("group", list(GROUPS))
def test_distance_to_matches_scipy_edt(group):
    for k, mask in enumerate(GROUPS[group]):
        got = distance_to(mask)
        assert got.dtype == np.float64 and got.shape == mask.shape
        if not mask.any():
            assert np.isinf(got).all(), k
            continue
        expected = ndimage.distance_transform_edt(~mask)
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12, err_msg=f"mask {k}")


@pytest.mark.parametrize("group", list(GROUPS))
def test_label8_matches_scipy_label_with_8_connectivity(group):
    for k, mask in enumerate(GROUPS[group]):
        labels, n = label8(mask)
        expected, n_expected = ndimage.label(mask, structure=EIGHT)
        assert labels.dtype == np.int32
        assert n == n_expected, k
        np.testing.assert_array_equal(labels, expected, err_msg=f"mask {k}")


@pytest.mark.parametrize("group", list(GROUPS))
def test_dilate8_matches_binary_dilation(group):
    for k, mask in enumerate(GROUPS[group]):
        expected = ndimage.binary_dilation(mask, structure=EIGHT)
        np.testing.assert_array_equal(dilate8(mask), expected, err_msg=f"mask {k}")


@pytest.mark.parametrize("width", [1, 3, 5, 9, 41])
@pytest.mark.parametrize("group", list(GROUPS))
def test_sliding_any_matches_maximum_filter1d(group, width):
    for k, mask in enumerate(GROUPS[group]):
        expected = ndimage.maximum_filter1d(mask.astype(np.uint8), size=width, axis=1,
                                            mode="constant", cval=0).astype(bool)
        got = sliding_any(mask, width)
        assert got.dtype == bool and got.shape == mask.shape
        np.testing.assert_array_equal(got, expected, err_msg=f"mask {k}")


def test_distance_to_hand_worked():
    # the docstring example, and a 3x3 with the feature in the middle: 1 to the sides, sqrt 2
    # to the corners
    np.testing.assert_array_equal(distance_to(np.array([[True, False, False]])), [[0.0, 1.0, 2.0]])
    mid = np.zeros((3, 3), dtype=bool)
    mid[1, 1] = True
    r2 = np.sqrt(2.0)
    np.testing.assert_allclose(distance_to(mid), [[r2, 1, r2], [1, 0, 1], [r2, 1, r2]])


def test_distance_to_accepts_non_bool_and_non_contiguous_input():
    mask = np.zeros((6, 8), dtype=np.int8)
    mask[2, 5] = 100
    expected = ndimage.distance_transform_edt(mask == 0)
    np.testing.assert_allclose(distance_to(mask != 0), expected)
    np.testing.assert_allclose(distance_to((mask != 0).T), expected.T)


def test_label8_joins_diagonals_and_numbers_in_raster_order():
    mask = np.array([
        [1, 0, 0, 1],
        [0, 1, 0, 0],
        [0, 0, 0, 1],
    ], dtype=bool)
    labels, n = label8(mask)
    # (0,0)-(1,1) touch at a corner: one component; (0,3) is second in raster order, (2,3) third
    assert n == 3
    np.testing.assert_array_equal(labels, [[1, 0, 0, 2], [0, 1, 0, 0], [0, 0, 0, 3]])


def test_label8_of_empty_and_full():
    labels, n = label8(np.zeros((4, 5), dtype=bool))
    assert n == 0 and not labels.any()
    labels, n = label8(np.ones((4, 5), dtype=bool))
    assert n == 1 and (labels == 1).all()


def test_dilate8_does_not_wrap_around_the_edges():
    mask = np.zeros((3, 4), dtype=bool)
    mask[0, 3] = True
    expected = np.array([[0, 0, 1, 1], [0, 0, 1, 1], [0, 0, 0, 0]], dtype=bool)
    np.testing.assert_array_equal(dilate8(mask), expected)


def test_sliding_any_clips_the_window_at_the_edges():
    mask = np.array([[1, 0, 0, 0, 0, 0, 1]], dtype=bool)
    np.testing.assert_array_equal(sliding_any(mask, 3).astype(int), [[1, 1, 0, 0, 0, 1, 1]])
    np.testing.assert_array_equal(sliding_any(mask, 1), mask)
