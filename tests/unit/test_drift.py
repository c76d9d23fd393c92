"""Pose drift: gmapping's odometry noise, the scan matcher, and drift as a switch."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mrexplore.config import LidarConfig, OdometryConfig, Scenario, SimConfig
from mrexplore.grid import Pose
from mrexplore.robot import frames
from mrexplore.robot.scanmatch import likelihood_field, match
from mrexplore.sim.drift import draw_from_motion
from mrexplore.sim.lidar import Lidar
from mrexplore.sim.loop import Simulation
from mrexplore.sim.raycast import RayCaster
from mrexplore.world import load_world


def test_no_motion_no_noise_and_noise_scales_with_motion():
    rng = np.random.default_rng(0)
    cfg = OdometryConfig(drift=True)
    assert draw_from_motion(cfg, Pose(0.0, 0.0, 0.0), rng) == Pose(0.0, 0.0, 0.0)
    short = [draw_from_motion(cfg, Pose(0.1, 0.0, 0.0), rng).yaw for _ in range(2000)]
    long = [draw_from_motion(cfg, Pose(1.0, 0.0, 0.0), rng).yaw for _ in range(2000)]
    # heading noise N(srt * d): 0.002 rad for 0.1 m, 0.02 rad for 1 m
    assert np.std(short) == pytest.approx(0.002, rel=0.1)
    assert np.std(long) == pytest.approx(0.02, rel=0.1)


def test_scan_matcher_reduces_an_offset_pose_error():
    world = load_world("office")
    spec = world.truth.spec
    logodds = np.where(world.truth.data == 100, 1.0, -1.0).astype(np.float32)
    field = likelihood_field(logodds, spec.resolution, 0.05)
    true = Pose(0.5, 0.3, 0.2)
    lidar = Lidar(LidarConfig(noise_sigma=0.0, offset_x=0.0), RayCaster(world.truth.data != 0, spec))
    x, y, angles, ranges = lidar.scan(true, np.random.default_rng(0))
    keep = np.isfinite(ranges)
    wx, wy = x + ranges[keep] * np.cos(angles[keep]), y + ranges[keep] * np.sin(angles[keep])
    points = np.stack(frames.apply(frames.inverse(true), wx, wy), axis=1)[::4]
    guess = Pose(true.x + 0.15, true.y - 0.15, true.yaw + 0.06)
    found, best, start = match(field, spec, guess, points, 0.05, 0.05, 5)
    assert best > start
    before, after = frames.error(guess, true), frames.error(found, true)
    # the field peaks at wall-cell centres, half a cell behind the faces the beams end on: a
    # single match keeps about a cell of error (scanmatch.likelihood_field), but the heading
    # comes back and the position error falls
    assert after[0] < 0.7 * before[0] and after[1] < math.radians(1.0)


def _metrics(**odometry):
    scenario = Scenario(world="office", strategy="nearest", sim=SimConfig(max_time=30.0),
                        odometry=OdometryConfig(**odometry))
    return Simulation(scenario).run()


def _comparable(metrics):
    return {k: v for k, v in metrics.items() if k not in ("wall_time_s", "real_time_factor", "scenario")}


def test_off_is_inert_whatever_the_other_keys():
    """Drift off: the odometry keys change nothing (the run is the thesis' exact-pose run)."""
    plain = _metrics().metrics
    tuned = _metrics(srr=0.5, stt=0.5, correction=False, lstep=0.2).metrics
    assert _comparable(plain) == _comparable(tuned)
    assert plain["pose_error_max_m"] is None
    assert all(a > 0.99 for a in plain["robot_map_accuracy"])


@pytest.mark.slow
def test_drift_grows_without_correction_and_stays_bounded_with_it():
    raw = _run_errors(correction=False)
    corrected = _run_errors(correction=True)
    third = len(raw) // 3
    assert raw[-third:].mean() > 2.0 * raw[:third].mean()  # raw drift grows with travel
    assert corrected.max() < 0.5 * raw.max()
    assert corrected.max() < 0.25


def _run_errors(correction: bool) -> np.ndarray:
    scenario = Scenario(world="office", strategy="nearest", sim=SimConfig(max_time=90.0),
                        odometry=OdometryConfig(drift=True, correction=correction))
    result = Simulation(scenario).run()
    columns = [v for k, v in result.trace.extra.items() if k.endswith("pose_err_m")]
    assert dataclasses.asdict(result.scenario.odometry)["drift"]
    return np.max(np.array(columns), axis=0)  # the worst robot at each evaluation
