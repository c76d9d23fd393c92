"""Map-to-map transform estimation from the maps themselves (merging without known starts).

multirobot_map_merge's pipeline without ``known_init_poses`` (m-explore
``map_merge/src/combine_grids/merging_pipeline.cpp: estimateTransforms``): each occupancy grid is
an 8-bit image; features are found with AKAZE in map_merge (``map_merge.cpp``), here with ORB
by default (OpenCV 5 moved AKAZE out of its main modules; ``merge.feature`` picks ORB, SIFT or,
where OpenCV has it, AKAZE);
OpenCV's ``AffineBestOf2NearestMatcher`` keeps the matches whose nearest descriptor is closer
than ``1 - match_conf`` times the second nearest, in both directions, and fits a partial affine
transform (rotation, uniform scale, translation) by RANSAC (``estimateAffinePartial2D``); the
match's confidence is ``inliers / (8 + 0.3 matches)`` (Brown and Lowe's rule, as OpenCV computes
it), and a pair is used when its confidence reaches ``estimation_confidence``
(``leaveBiggestComponent``). Fewer than 6 matches give confidence 0 (OpenCV's
``num_matches_thresh1``). Departures: the image has map_server's PGM shades (free 254, occupied
0, unknown 205) instead of the raw int8 values map_merge views as CV_8UC1 (unknown 255, free 0,
occupied 100), which placed more pairs correctly; a match whose scale is off by more than
``max_scale_error`` is refused (maps of one resolution differ by a rigid transform); pairs are
matched one at a time (no bundle adjustment over the whole team).

OpenCV (``opencv-python-headless``) is an optional dependency: ``pip install mrexplore[merge]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mrexplore.config import MergeConfig
from mrexplore.errors import InputError
from mrexplore.grid import FREE, OCCUPIED, GridSpec, Pose

MIN_MATCHES = 6  # OpenCV BestOf2NearestMatcher num_matches_thresh1
# the image of a map: map_server's PGM shades (in a trial with no confidence bar, 10 of 16
# robot-map pairs placed within 0.5 m / 5 deg against 7 with map_merge's raw values)
PGM_FREE, PGM_OCCUPIED, PGM_UNKNOWN = 254, 0, 205
ORB_FEATURES = 1500  # OpenCV's OrbFeaturesFinder default nfeatures (cv::ORB's own default is 500)


@dataclass(frozen=True)
class Alignment:
    """An estimated transform between two maps and how sure the match is.

    Attributes:
        transform: the pose of the second map's frame in the first map's frame.
        confidence: ``inliers / (8 + 0.3 matches)``.
        matches, inliers: feature matches after the ratio test, and RANSAC's inliers.
        scale: the fitted scale (1 for a perfect rigid match).
    """

    transform: Pose
    confidence: float
    matches: int
    inliers: int
    scale: float


def _cv2():
    try:
        import cv2
    except ImportError:
        raise InputError("merging without known starts needs OpenCV: install mrexplore[merge] "
                         "(opencv-python-headless)") from None
    return cv2


def _finder(cv2, feature: str):
    """The feature detector: ORB, SIFT, or AKAZE where this OpenCV has it (OpenCV 5 moved AKAZE
    out of the main modules)."""
    if feature == "akaze":
        if not hasattr(cv2, "AKAZE_create"):
            raise InputError(f"merge.feature=akaze: OpenCV {cv2.__version__} has no AKAZE "
                             "(OpenCV 5 moved it to opencv-contrib); use merge.feature=orb or sift")
        return cv2.AKAZE_create()
    return cv2.SIFT_create() if feature == "sift" else cv2.ORB_create(nfeatures=ORB_FEATURES)


def _features(cv2, grid: np.ndarray, spec: GridSpec, feature: str):
    """Key points [m] (n, 2) in the map's frame and their descriptors."""
    image = np.full(grid.shape, PGM_UNKNOWN, dtype=np.uint8)
    image[grid == FREE] = PGM_FREE
    image[grid == OCCUPIED] = PGM_OCCUPIED
    keypoints, descriptors = _finder(cv2, feature).detectAndCompute(image, None)
    if descriptors is None or not keypoints:
        return np.zeros((0, 2)), None
    pixels = np.array([k.pt for k in keypoints], dtype=np.float64)
    # OpenCV puts pixel centres at whole coordinates; column = x, row = y (our row 0 is min y)
    points = np.stack([spec.origin_x + (pixels[:, 0] + 0.5) * spec.resolution,
                       spec.origin_y + (pixels[:, 1] + 0.5) * spec.resolution], axis=1)
    return points, descriptors


def _ratio_matches(cv2, d1, d2, ratio: float) -> list[tuple[int, int]]:
    """BestOf2NearestMatcher: pairs (i in 1, j in 2) passing the ratio test either way."""
    matcher = cv2.BFMatcher(cv2.NORM_L2 if d1.dtype == np.float32 else cv2.NORM_HAMMING)
    pairs: set[tuple[int, int]] = set()
    for flip, (a, b) in enumerate(((d1, d2), (d2, d1))):
        if len(b) < 2:
            continue
        for knn in matcher.knnMatch(a, b, k=2):
            if len(knn) == 2 and knn[0].distance < ratio * knn[1].distance:
                pair = (knn[0].queryIdx, knn[0].trainIdx)
                pairs.add(pair[::-1] if flip else pair)
    return sorted(pairs)


def estimate(first: np.ndarray, first_spec: GridSpec, second: np.ndarray, second_spec: GridSpec,
             config: MergeConfig) -> Alignment | None:
    """The pose of ``second``'s map frame in ``first``'s, or None when no confident match.

    Args:
        first, second: int8 occupancy grids (-1 / 0 / 100), each of its spec's shape.
        config: ``feature``, ``match_conf``, ``ransac_px``, ``confidence``, ``max_scale_error``.
    """
    cv2 = _cv2()
    p1, d1 = _features(cv2, first, first_spec, config.feature)
    p2, d2 = _features(cv2, second, second_spec, config.feature)
    if d1 is None or d2 is None:
        return None
    pairs = _ratio_matches(cv2, d1, d2, 1.0 - config.match_conf)
    if len(pairs) < MIN_MATCHES:
        return None
    idx = np.array(pairs)
    src, dst = p2[idx[:, 1]], p1[idx[:, 0]]
    matrix, mask = cv2.estimateAffinePartial2D(
        src.astype(np.float32), dst.astype(np.float32), method=cv2.RANSAC,
        ransacReprojThreshold=config.ransac_px * first_spec.resolution)
    if matrix is None:
        return None
    inliers = int(np.count_nonzero(mask))
    confidence = inliers / (8.0 + 0.3 * len(pairs))
    scale = math.hypot(matrix[0, 0], matrix[1, 0])
    if confidence < config.confidence or abs(scale - 1.0) > config.max_scale_error:
        return None
    yaw = math.atan2(matrix[1, 0], matrix[0, 0])
    return Alignment(Pose(float(matrix[0, 2]), float(matrix[1, 2]), yaw), confidence, len(pairs),
                     inliers, scale)
