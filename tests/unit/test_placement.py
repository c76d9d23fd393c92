"""The placement model (merging without known starts) on synthetic maps, and short runs with it."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from mrexplore.config import MergeConfig, Scenario
from mrexplore.errors import InputError
from mrexplore.experiments.settings import apply_settings
from mrexplore.grid import UNKNOWN, GridSpec, Point, Pose
from mrexplore.robot import frames
from mrexplore.robot.status import GoalStatus
from mrexplore.sim.loop import Simulation
from mrexplore.sim.placement import PlacementModel, warp, wrong
from mrexplore.world import load_world

pytest.importorskip("cv2", reason="merging without known starts needs OpenCV (mrexplore[merge])")


def crop(world: str, x0: float, y0: float, x1: float, y1: float,
         margin: int = 40) -> tuple[np.ndarray, GridSpec]:
    """The truth of ``world`` over the box [m], on its lattice, in ``margin`` unknown cells: a map
    a robot could have made (ORB finds no key points within 31 pixels of an image's edge)."""
    truth = load_world(world).truth
    spec = truth.spec
    r0, c0 = spec.cell_of(x0, y0)
    r1, c1 = spec.cell_of(x1, y1)
    grid = np.full((r1 - r0 + 2 * margin, c1 - c0 + 2 * margin), UNKNOWN, dtype=np.int8)
    grid[margin:-margin, margin:-margin] = truth.data[r0:r1, c0:c1]
    res = spec.resolution
    out = GridSpec(rows=grid.shape[0], cols=grid.shape[1], resolution=res,
                   origin_x=spec.origin_x + (c0 - margin) * res, origin_y=spec.origin_y + (r0 - margin) * res)
    return grid, out


@dataclass
class View:
    """A TeamView of fixed maps (world frame), poses, goals and statuses."""

    maps: list[np.ndarray]
    specs: list[GridSpec]
    pose_list: list[Pose]
    goal_list: list[Point | None] = field(default_factory=list)
    map_stamp: int = 0

    def published_maps(self):
        return self.maps

    def published_specs(self):
        return self.specs

    def poses(self):
        return self.pose_list

    def goals(self):
        return self.goal_list or [None] * len(self.maps)

    def statuses(self):
        return [GoalStatus.NONE] * len(self.maps)

    def alive(self):
        return [True] * len(self.maps)


def model(view: View, map_frames: list[Pose]) -> PlacementModel:
    return PlacementModel(MergeConfig(), map_frames, view.specs, view, (-7.5, -12.5))


# robot 1 maps the office's lower half, robot 2 an overlapping middle band; robot 2 started at a
# pose turned by 30 deg, so its own-frame map (what the estimator sees) is a rotated, shifted copy
LOWER, MIDDLE = crop("office", -7.5, -12.5, 7.5, 2.0), crop("office", -7.5, -6.0, 7.5, 8.0)
FRAMES = [Pose(0.3, -0.2, 0.0), Pose(-4.0, -1.0, math.radians(30.0))]


def test_a_rotated_shifted_copy_of_a_region_is_placed_close_to_the_truth():
    view = View([LOWER[0], MIDDLE[0]], [LOWER[1], MIDDLE[1]], list(FRAMES))
    placement = model(view, FRAMES)
    assert not placement.placed(1)
    placement.estimate(view, 4.0)
    assert placement.placed(1) and placement.placed_at == [0.0, 4.0]
    err_m, err_deg = placement.error[1]
    assert err_m < 0.5 and err_deg < 5.0 and not wrong(err_m, err_deg)
    assert placement.wrong_merges == 0 and placement.placements == 1
    # the team map holds robot 2's map where the truth has it (nearly: the placement error)
    team = placement.team
    assert placement.team_spec.contains_point(0.0, 7.5)
    assert np.count_nonzero(team != UNKNOWN) > np.count_nonzero(LOWER[0] != UNKNOWN)


def test_an_unrelated_map_is_never_placed():
    maze = crop("maze", -15.0, -10.0, 0.0, 4.0)
    view = View([LOWER[0], maze[0]], [LOWER[1], maze[1]], list(FRAMES))
    placement = model(view, FRAMES)
    for t in (0.0, 2.0, 4.0):
        placement.estimate(view, t)
    assert not placement.placed(1) and placement.placed_at == [0.0, None]
    assert placement.placements == 0 and placement.error[1] is None


def test_a_goal_on_the_team_map_is_driven_to_through_the_inverse_placement():
    view = View([LOWER[0], MIDDLE[0]], [LOWER[1], MIDDLE[1]], list(FRAMES))
    placement = model(view, FRAMES)
    goal = Point(1.0, 2.0)
    assert placement.to_world(1, goal) == goal  # not placed: its own frame, unchanged
    error = Pose(0.4, -0.3, math.radians(10.0))
    placement.transforms[1] = error  # placed 0.5 m and 10 deg off
    x, y = placement.to_world(1, goal)
    back = frames.apply(error, x, y)
    assert math.isclose(float(back[0]), 1.0, abs_tol=1e-9) and math.isclose(float(back[1]), 2.0, abs_tol=1e-9)
    assert math.hypot(x - 1.0, y - 2.0) > 0.1  # a wrong placement sends it elsewhere
    assert placement.to_world(0, goal) == goal  # robot 1 is the reference


def test_an_unplaced_robot_knows_its_own_map_and_reads_teammates_in_its_own_frame():
    poses = [Pose(1.0, -10.0, 0.0), Pose(-3.0, 5.0, 0.5)]
    view = View([LOWER[0], MIDDLE[0]], [LOWER[1], MIDDLE[1]], poses)
    placement = model(view, FRAMES)
    view.pose_list = [Pose(2.0, -9.0, 0.1), Pose(-2.0, 4.0, 0.7)]  # both moved since the start
    view.goal_list = [Point(3.0, -8.0), Point(-1.0, 3.0)]
    obs = placement.observe(view, 5.0, 1)
    assert obs.me == 1 and obs.robot_maps[1] is MIDDLE[0] and obs.poses[1] == view.pose_list[1]
    assert obs.goals[1] == view.goal_list[1]
    assert not np.any(obs.robot_maps[0] != UNKNOWN)  # robot 1's map: not usable by it
    # robot 1's pose and goal are heard (no radio limit), reported in robot 1's frame (the
    # team's) and read as if in robot 2's own: moved by F_2 F_1^-1
    misread = frames.compose(FRAMES[1], frames.inverse(FRAMES[0]))
    want = frames.compose(misread, view.pose_list[0])
    gx, gy = frames.apply(misread, 3.0, -8.0)
    assert obs.heard[0] == 5.0
    assert math.isclose(obs.poses[0].x, want.x, abs_tol=1e-9)
    assert math.isclose(obs.poses[0].y, want.y, abs_tol=1e-9)
    assert math.isclose(obs.goals[0].x, float(gx), abs_tol=1e-9)
    assert math.isclose(obs.goals[0].y, float(gy), abs_tol=1e-9)
    assert math.hypot(obs.poses[0].x - view.pose_list[0].x, obs.poses[0].y - view.pose_list[0].y) > 0.1
    # its merged map is its own map where that is known, and every pose it is given lies on it
    own = obs.robot_map_on(1)
    assert np.array_equal(own[own != UNKNOWN], obs.merged[own != UNKNOWN])
    assert all(obs.spec.contains_point(p.x, p.y) for p in obs.poses)
    # robot 1, the reference, cannot use robot 2's map either, and reads its reports the same way
    ref = placement.observe(view, 5.0, 0)
    assert not np.any(ref.robot_maps[1] != UNKNOWN)
    assert ref.poses[0] == view.pose_list[0] and ref.goals[0] == view.goal_list[0]
    back = frames.compose(frames.compose(FRAMES[0], frames.inverse(FRAMES[1])), view.pose_list[1])
    assert math.isclose(ref.poses[1].x, back.x, abs_tol=1e-9) and ref.goals[1] is not None


def test_warp_by_a_quarter_turn_is_exact():
    grid = np.arange(12, dtype=np.int8).reshape(3, 4)
    spec = GridSpec(rows=3, cols=4, resolution=0.5, origin_x=0.0, origin_y=0.0)
    out, out_spec = warp(grid, spec, Pose(0.0, 0.0, math.pi / 2))
    # row 0 is the lowest y: a counter-clockwise turn in the world is clockwise on the array
    assert out.shape == (4, 3) and np.array_equal(out, np.rot90(grid, -1))
    assert out_spec.origin_x == -1.5 and out_spec.origin_y == 0.0
    assert warp(grid, spec, frames.IDENTITY)[0] is grid


def _scenario(**settings) -> Scenario:
    base = {"merge.known_starts": False, "sim.max_time": 40.0}
    return apply_settings(Scenario(world="office", start="near", strategy="nearest", seed=1),
                          {**base, **settings})


def test_unknown_starts_refuse_comms_and_drift():
    for key, value in (("comms.radius", 5.0), ("odometry.drift", True)):
        with pytest.raises(InputError, match="known_starts=false cannot be combined"):
            Simulation(_scenario(**{key: value}))


@pytest.mark.slow
def test_a_short_run_places_the_team_and_repeats_exactly():
    def metrics():
        got = Simulation(_scenario()).run().metrics
        return json.loads(json.dumps({k: v for k, v in got.items()
                                      if k not in ("wall_time_s", "real_time_factor")}))

    first = metrics()
    assert first["placed_at_s"][0] == 0.0 and first["transform_error_m"][0] == 0.0
    assert len(first["placed_at_s"]) == 3 and first["placements"] >= 1
    assert first["wrong_merges"] is not None and 0.0 <= first["team_map_accuracy"] <= 1.0
    placed = [i for i, at in enumerate(first["placed_at_s"]) if at is not None]
    assert all(first["transform_error_m"][i] is not None for i in placed)
    assert first == metrics()
    known = Simulation(_scenario(**{"merge.known_starts": True, "sim.max_time": 5.0})).run().metrics
    assert known["placed_at_s"] is None and known["wrong_merges"] is None
