"""kinematics: velocity limits, exact unicycle motion, disc collision tests, and the invariant that
a robot whose moves are checked with disc_hits_cells never overlaps a wall."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mrexplore.config import RobotConfig
from mrexplore.grid import GridSpec, Pose
from mrexplore.sim.kinematics import disc_hits_cells, discs_overlap, integrate, limit_velocity

ROBOT = RobotConfig()
DT = 0.1


def brute_force_hits(blocked, spec, x, y, radius) -> bool:
    """True if the disc leaves the grid or reaches into a blocked cell's square (loops)."""
    x0, x1, y0, y1 = spec.bounds
    if x - radius < x0 or x + radius > x1 or y - radius < y0 or y + radius > y1:
        return True
    for row in range(spec.rows):
        for col in range(spec.cols):
            if blocked[row, col] and square_distance(spec, row, col, x, y) < radius:
                return True
    return False


def square_distance(spec, row, col, x, y) -> float:
    """Distance [m] from (x, y) to the closed square of cell (row, col)."""
    left = spec.origin_x + col * spec.resolution
    bottom = spec.origin_y + row * spec.resolution
    dx = max(left - x, 0.0, x - (left + spec.resolution))
    dy = max(bottom - y, 0.0, y - (bottom + spec.resolution))
    return math.hypot(dx, dy)


velocities = st.floats(-ROBOT.v_max, ROBOT.v_max)
turn_rates = st.floats(-ROBOT.w_max, ROBOT.w_max)
commands = st.floats(-5.0, 5.0)


@settings(max_examples=100, deadline=None)
@given(v=velocities, w=turn_rates, v_cmd=commands, w_cmd=commands,
       dt=st.floats(0.01, 1.0))
def test_limit_velocity_respects_speed_and_acceleration_limits(v, w, v_cmd, w_cmd, dt):
    v_new, w_new = limit_velocity(v, w, v_cmd, w_cmd, ROBOT, dt)
    assert abs(v_new) <= ROBOT.v_max and abs(w_new) <= ROBOT.w_max
    assert abs(v_new - v) <= ROBOT.acc_lin * dt * (1 + 1e-12)
    assert abs(w_new - w) <= ROBOT.acc_ang * dt * (1 + 1e-12)
    # a command within reach and within the limits is met exactly
    if abs(v_cmd - v) <= ROBOT.acc_lin * dt and abs(v_cmd) <= ROBOT.v_max:
        assert v_new == v_cmd
    # otherwise the velocity moves toward the command, never away from it
    assert abs(v_new - v_cmd) <= abs(v - v_cmd) + 1e-15


def test_limit_velocity_hand_worked():
    # from rest toward full speed: one step of 0.05 m/s^2 x 0.1 s (a body limit that binds)
    slow = dataclasses.replace(ROBOT, acc_lin=0.05, acc_ang=2.0)
    assert limit_velocity(0.0, 0.0, 1.0, 5.0, slow, DT) == pytest.approx((0.005, 0.2))
    # the default body (Gazebo applies a command at once): the command within the limits
    assert limit_velocity(0.0, 0.0, 1.0, 5.0, ROBOT, DT) == pytest.approx((0.3, 0.9))
    # close to the limit: clipped at v_max / w_max
    assert limit_velocity(0.298, 0.85, 1.0, 5.0, ROBOT, DT) == pytest.approx((0.3, 0.9))
    assert limit_velocity(0.1, -0.5, 0.1, -0.5, ROBOT, DT) == (0.1, -0.5)


def test_integrate_straight_turn_and_arc():
    moved = integrate(Pose(1.0, 2.0, math.pi / 2), 0.3, 0.0, 2.0)
    assert moved == pytest.approx((1.0, 2.6, math.pi / 2))
    turned = integrate(Pose(1.0, 2.0, 3.0), 0.0, 0.5, 1.0)
    assert turned[:2] == pytest.approx((1.0, 2.0))
    assert turned.yaw == pytest.approx(3.5 - 2 * math.pi)  # wrapped into (-pi, pi]
    # a quarter circle of radius v / w = 1 m, counter-clockwise, from the origin heading east
    arc = integrate(Pose(0.0, 0.0, 0.0), 1.0, 1.0, math.pi / 2)
    assert arc == pytest.approx((1.0, 1.0, math.pi / 2))


@settings(max_examples=100, deadline=None)
@given(x=st.floats(-10, 10), y=st.floats(-10, 10), yaw=st.floats(-math.pi, math.pi),
       v=st.floats(-0.5, 0.5), w=st.floats(-2.0, 2.0), dt=st.floats(0.01, 1.0))
def test_integrate_moves_along_a_circle_of_radius_v_over_w(x, y, yaw, v, w, dt):
    new = integrate(Pose(x, y, yaw), v, w, dt)
    assert -math.pi <= new.yaw <= math.pi
    assert math.cos(new.yaw - (yaw + w * dt)) == pytest.approx(1.0)
    chord = math.hypot(new.x - x, new.y - y)
    # The arc formula (v / w) (sin(yaw + w dt) - sin(yaw)) cancels digits as w -> 0: just above
    # the 1e-9 rad/s switch to the straight line it is off by about |v / w| eps ~ 1e-7 m. Allow a
    # micrometre; a wrong radius, direction or step would be off by millimetres or more.
    tol = 1e-6
    expected = abs(v) * dt if abs(w) < 1e-9 else abs(2 * v / w * math.sin(w * dt / 2))
    assert chord == pytest.approx(expected, abs=tol)
    # the arc never covers more ground than the path length
    assert chord <= abs(v) * dt + tol
    # a tiny turn rate moves like a straight line
    near = integrate(Pose(x, y, yaw), v, 1e-8, dt)
    straight = integrate(Pose(x, y, yaw), v, 0.0, dt)
    assert near[:2] == pytest.approx(straight[:2], abs=1e-7)


SPEC = GridSpec(rows=12, cols=15, resolution=0.1, origin_x=-0.3, origin_y=0.2)


@pytest.mark.parametrize("seed", range(8))
def test_disc_hits_cells_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random(SPEC.shape) < (0.02, 0.1, 0.3)[seed % 3]
    x0, x1, y0, y1 = SPEC.bounds
    for _ in range(150):
        x = rng.uniform(x0 - 0.1, x1 + 0.1)
        y = rng.uniform(y0 - 0.1, y1 + 0.1)
        radius = rng.uniform(0.01, 0.4)
        expected = brute_force_hits(blocked, SPEC, x, y, radius)
        assert disc_hits_cells(blocked, SPEC, x, y, radius) == expected, (x, y, radius)


def test_disc_hits_cells_touching_is_allowed():
    spec = GridSpec(rows=5, cols=5, resolution=1.0, origin_x=0.0, origin_y=0.0)
    blocked = np.zeros(spec.shape, dtype=bool)
    blocked[2, 3] = True  # square x in [3, 4], y in [2, 3]
    assert not disc_hits_cells(blocked, spec, 2.5, 2.5, 0.5)  # touches the west face
    assert disc_hits_cells(blocked, spec, 2.5, 2.5, 0.5001)
    # toward the corner (3, 2): distance sqrt(0.5) from (2.5, 1.5)
    assert not disc_hits_cells(blocked, spec, 2.5, 1.5, 0.7)
    assert disc_hits_cells(blocked, spec, 2.5, 1.5, 0.71)
    # leaving the grid counts as a hit; exactly on its edge does not
    assert not disc_hits_cells(blocked, spec, 0.5, 0.5, 0.5)
    assert disc_hits_cells(blocked, spec, 0.5, 0.5, 0.51)
    assert disc_hits_cells(blocked, spec, 4.9, 0.5, 0.2)


def test_discs_overlap():
    assert not discs_overlap(0.0, 0.0, [], 0.2)
    assert not discs_overlap(0.0, 0.0, [(0.4, 0.0)], 0.2)  # touching is allowed
    assert discs_overlap(0.0, 0.0, [(5.0, 5.0), (0.3, 0.2)], 0.2)
    assert not discs_overlap(0.0, 0.0, [(0.3, 0.3)], 0.2)


def simulate(blocked, spec, radius, rng, steps=60) -> tuple[int, int]:
    """Drive a disc robot with random commands, refusing every move that disc_hits_cells refuses,
    and check by brute force after each accepted move that it overlaps no wall and stays on the
    grid. Returns the numbers of accepted and refused moves."""
    starts = [(r, c) for r, c in np.argwhere(~blocked)
              if not disc_hits_cells(blocked, spec, *spec.point_of(r, c), radius)]
    if not starts:
        return 0, 0
    x, y = spec.point_of(*starts[rng.integers(len(starts))])
    pose, v, w = Pose(x, y, rng.uniform(-math.pi, math.pi)), 0.0, 0.0
    robot = RobotConfig(radius=radius, acc_lin=1.0, acc_ang=10.0)
    wall_cells = np.argwhere(blocked)
    x0, x1, y0, y1 = spec.bounds
    accepted = refused = 0
    for _ in range(steps):
        v, w = limit_velocity(v, w, rng.uniform(-1, 1), rng.uniform(-3, 3), robot, DT)
        new = integrate(pose, v, w, DT)
        if disc_hits_cells(blocked, spec, new.x, new.y, radius):
            refused += 1
            v = w = 0.0  # the runner refuses the move and stops the robot
            continue
        accepted += 1
        pose = new
        assert x0 <= pose.x - radius and pose.x + radius <= x1
        assert y0 <= pose.y - radius and pose.y + radius <= y1
        nearest = min((square_distance(spec, r, c, pose.x, pose.y) for r, c in wall_cells),
                      default=math.inf)
        assert nearest >= radius, (pose, radius)
    return accepted, refused


GRID14 = GridSpec(rows=14, cols=14, resolution=0.1, origin_x=0.0, origin_y=0.0)


@settings(max_examples=60, deadline=None)
@given(
    walls=st.lists(st.tuples(st.integers(0, 13), st.integers(0, 13)), max_size=25),
    seed=st.integers(0, 2**32 - 1),
    radius=st.sampled_from([0.05, 0.18, 0.25]),
)
def test_a_robot_that_refuses_hitting_moves_never_overlaps_a_wall(walls, seed, radius):
    blocked = np.zeros(GRID14.shape, dtype=bool)
    for r, c in walls:
        blocked[r, c] = True
    simulate(blocked, GRID14, radius, np.random.default_rng(seed))


def test_the_overlap_simulation_accepts_and_refuses_moves():
    totals = np.zeros(2, dtype=int)
    for seed in range(10):
        rng = np.random.default_rng(seed)
        blocked = rng.random(GRID14.shape) < 0.08
        totals += simulate(blocked, GRID14, 0.18, rng)
    assert totals.min() > 50, totals  # both branches of the property were exercised
