"""Pose drift: each robot's believed pose from noisy odometry, corrected by scan matching.

Off by default (``odometry.drift`` false: exact poses, the thesis' set-up). Each robot keeps an
``offset``, the transform from the world to its map frame as it believes it: ``believed = offset ⊕
true``. At each scan the mapper integrates (gmapping's granularity: ``mapping.linear_update``,
``angular_update``, ``temporal_update``), the motion since the previous one gets
openslam_gmapping's motion-model noise (``MotionModel::drawFromMotion(p, pnew, pold)``,
motionmodel.cpp, with the seed's ``srr srt str stt``), the scan matcher of
:mod:`mrexplore.robot.scanmatch` corrects the believed pose against the robot's own map (its
likelihood field is refreshed when the robot publishes its map), and the scan is integrated at the
believed pose. Between scans the believed pose follows the true motion exactly (odometry's error
is drawn per integrated scan, as gmapping draws it per processed scan). The robot's map frame is
the world frame (the starts are known: drift together with ``merge.known_starts=false`` is
refused for now).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mrexplore.config import MappingConfig, OdometryConfig
from mrexplore.grid import GridSpec, Pose
from mrexplore.robot import frames
from mrexplore.robot.scanmatch import likelihood_field, match
from mrexplore.sim.scan import Scan

ODOMETRY_STREAM = 0x0D0  # the SeedSequence child key of the odometry noise (distinct from the loop's)


def draw_from_motion(config: OdometryConfig, delta: Pose, rng: np.random.Generator) -> Pose:
    """gmapping's odometry noise on a motion ``delta`` (in the frame of the pose it starts from).

    motionmodel.cpp: ``sxy = 0.3 srr``; x gets ``N(srr|dx| + str|dth| + sxy|dy|)``, y gets
    ``N(srr|dy| + str|dth| + sxy|dx|)``, the heading ``N(stt|dth| + srt sqrt(dx^2 + dy^2))``
    (standard deviations).
    """
    sxy = 0.3 * config.srr
    dx, dy, dth = abs(delta.x), abs(delta.y), abs(delta.yaw)
    sigma = np.array([config.srr * dx + config.str * dth + sxy * dy,
                      config.srr * dy + config.str * dth + sxy * dx,
                      config.stt * dth + config.srt * math.hypot(dx, dy)])
    n = rng.standard_normal(3) * sigma
    return Pose(delta.x + n[0], delta.y + n[1], frames.wrap(delta.yaw + n[2]))


@dataclass
class Odometry:
    """One robot's believed pose (see the module docstring)."""

    offset: Pose  # world -> the robot's map frame, as the robot believes it
    last_true: Pose | None = None
    field: np.ndarray | None = None  # the likelihood field of the robot's map, at its last publish
    field_spec: GridSpec | None = None

    def believed(self, true: Pose) -> Pose:
        return frames.compose(self.offset, true)

    def to_map(self, x, y) -> tuple[np.ndarray, np.ndarray]:
        """World points [m] in the robot's believed map frame."""
        return frames.apply(self.offset, x, y)


@dataclass
class Drift:
    """The odometry of every robot, and the pose-error trace the evaluator reads."""

    config: OdometryConfig
    odometry: list[Odometry]
    rngs: list[np.random.Generator]
    frames_in_world: list[Pose]  # the true pose of each robot's map frame in the world

    @classmethod
    def of(cls, config: OdometryConfig, seed: int, map_frames: list[Pose]) -> Drift:
        """``map_frames``: the true pose of each robot's map frame in the world."""
        seq = np.random.SeedSequence(seed, spawn_key=(ODOMETRY_STREAM,))
        rngs = [np.random.default_rng(s) for s in seq.spawn(len(map_frames))]
        return cls(config, [Odometry(frames.inverse(f)) for f in map_frames], rngs, list(map_frames))

    def believed(self, i: int, true: Pose) -> Pose:
        return self.odometry[i].believed(true)

    def scan_pose(self, i: int, true: Pose, scan: Scan, mapping: MappingConfig) -> Pose:
        """The believed pose of robot ``i`` at an integrated scan taken at ``true``: odometry with
        noise since the last one, then (with ``correction``) matched to the robot's map."""
        odo, cfg = self.odometry[i], self.config
        guess = odo.believed(true)
        if cfg.drift and odo.last_true is not None:
            noisy = draw_from_motion(cfg, frames.between(odo.last_true, true), self.rngs[i])
            guess = frames.compose(odo.believed(odo.last_true), noisy)
        odo.last_true = true
        if cfg.drift and cfg.correction and odo.field is not None and odo.field_spec is not None:
            points = self._points(true, scan, mapping.used_range)
            pose, best, start = match(odo.field, odo.field_spec, guess, points, cfg.lstep, cfg.astep,
                                      cfg.iterations)
            if best > start and math.hypot(pose.x - guess.x, pose.y - guess.y) <= cfg.max_correction:
                guess = pose
        odo.offset = frames.compose(guess, frames.inverse(true))
        return guess

    def _points(self, true: Pose, scan: Scan, used_range: float) -> np.ndarray:
        """(n, 2) end points [m] of the scan's returns, in the robot frame (what its laser gives)."""
        keep = np.isfinite(scan.ranges) & (scan.ranges < used_range)
        keep[np.arange(keep.size) % self.config.beam_skip != 0] = False
        r, a = scan.ranges[keep], scan.angles[keep]
        wx, wy = scan.x + r * np.cos(a), scan.y + r * np.sin(a)
        px, py = frames.apply(frames.inverse(true), wx, wy)
        return np.stack([px, py], axis=1)

    def refresh(self, i: int, logodds: np.ndarray, spec: GridSpec) -> None:
        """Robot ``i`` published its map: its matcher matches against this map from now on."""
        if self.config.drift and self.config.correction:
            self.odometry[i].field = likelihood_field(logodds, spec.resolution, self.config.sigma)
            self.odometry[i].field_spec = spec

    def errors(self, true_poses: list[Pose]) -> dict[str, float]:
        """The trace columns ``r<i>_pose_err_m`` and ``r<i>_heading_err_deg``: each robot's
        believed pose against the truth, both in the robot's map frame."""
        out = {}
        for i, (o, p, f) in enumerate(zip(self.odometry, true_poses, self.frames_in_world, strict=True)):
            dxy, dyaw = frames.error(o.believed(p), frames.compose(frames.inverse(f), p))
            out[f"r{i + 1}_pose_err_m"] = dxy
            out[f"r{i + 1}_heading_err_deg"] = math.degrees(dyaw)
        return out
