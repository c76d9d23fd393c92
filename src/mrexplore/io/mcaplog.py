"""A run as a ROS 2 MCAP log, for Foxglove and RViz (``docs/visualisation.md``).

Topics and frames are the seed system's (``takoyakee/mrs_env_simulator`` launch files and RViz
configuration, ``takoyakee/cfe_module``'s parameter file, move_base and navfn), per robot N:

=================================== ============================== ==============================
topic                               type                           when
=================================== ============================== ==============================
``/robot_N/map``                    nav_msgs/OccupancyGrid         each map publication (gmapping)
``/merged_map``                     nav_msgs/OccupancyGrid         each merge
``/robot_N/base_scan``              sensor_msgs/LaserScan          each scan the simulator takes
``/tf``                             tf2_msgs/TFMessage             every step
``/robot_N/move_base_node/NavfnROS/plan``  nav_msgs/Path           each new plan (empty: none)
``/robot_N/move_base_node/current_goal``   geometry_msgs/PoseStamped  each new goal
``/robot_N/move_base/status``       actionlib_msgs/GoalStatusArray each change of goal or status
=================================== ============================== ==============================

Frames: ``map`` is the world frame (the seed's ``robot_1/map``); ``/tf`` carries ``map`` ->
``robot_N/odom`` (the start pose: odometry starts at zero where the robot starts, and gmapping's
map -> odom correction is the identity, poses being exact), ``robot_N/odom`` ->
``robot_N/base_link`` (the true pose) and ``robot_N/base_link`` -> ``robot_N/base_laser_link``
(the lidar's mounting offset). The maps are held in the world frame and stamped ``map``. Every
stamp is simulated time (log time = header stamp, nanoseconds from the run's start).

Messages are encoded here as CDR (little endian, ROS 2's XCDR1) straight from the numpy arrays
and written with :mod:`mcap`'s writer under the ``ros2`` profile, with the ``ros2msg`` schema
texts of :mod:`mrexplore.io.ros2msgs`. ``mcap_ros2``'s encoder writes arrays element by element
(20 ms for one 60 000-cell map), which would double the wall time of a run.
"""

from __future__ import annotations

import json
import math
import struct
from typing import TYPE_CHECKING, Any

import numpy as np

from mrexplore import __version__
from mrexplore.grid import GridSpec, Pose
from mrexplore.io.outfile import PendingFile
from mrexplore.io.ros2msgs import msgdef
from mrexplore.robot.status import GoalStatus

if TYPE_CHECKING:
    from mrexplore.sim.loop import Simulation

__all__ = ["ACTIONLIB_STATUS", "McapLog", "topics"]

# actionlib_msgs/GoalStatus codes of the statuses a goal can have (NONE: no goal, an empty list)
ACTIONLIB_STATUS = {GoalStatus.PENDING: 0, GoalStatus.ACTIVE: 1, GoalStatus.PREEMPTED: 2,
                    GoalStatus.SUCCEEDED: 3, GoalStatus.ABORTED: 4}
WORLD_FRAME = "map"


def topics(robot: int) -> dict[str, str]:
    """Robot ``robot``'s (1-based) topic names, by what they carry."""
    ns = f"/robot_{robot}"
    return {"map": f"{ns}/map", "scan": f"{ns}/base_scan", "plan": f"{ns}/move_base_node/NavfnROS/plan",
            "goal": f"{ns}/move_base_node/current_goal", "status": f"{ns}/move_base/status"}


class Cdr:
    """A CDR little-endian message being built (alignment counted after the 4-byte header)."""

    def __init__(self) -> None:
        self.buf = bytearray(b"\x00\x01\x00\x00")

    def _pack(self, fmt: str, size: int, *values: Any) -> None:
        self.buf += b"\x00" * (-(len(self.buf) - 4) % size)
        self.buf += struct.pack("<" + fmt, *values)

    def u8(self, v: int) -> None:
        self.buf += struct.pack("<B", v)

    def u32(self, v: int) -> None:
        self._pack("I", 4, v)

    def time(self, ns: int) -> None:
        """builtin_interfaces/Time of ``ns`` nanoseconds."""
        sec, nanosec = divmod(ns, 1_000_000_000)
        self._pack("iI", 4, sec, nanosec)

    def f32(self, *v: float) -> None:
        self._pack(f"{len(v)}f", 4, *v)

    def f64(self, *v: float) -> None:
        self._pack(f"{len(v)}d", 8, *v)

    def string(self, s: str) -> None:
        data = s.encode() + b"\x00"
        self.u32(len(data))
        self.buf += data

    def array(self, values: np.ndarray, dtype: str) -> None:
        """A sequence of primitives: its length, then the values (aligned to their size)."""
        data = np.ascontiguousarray(values, dtype=np.dtype(dtype).newbyteorder("<"))
        self.u32(data.size)
        self.buf += b"\x00" * (-(len(self.buf) - 4) % data.itemsize)
        self.buf += data.tobytes()

    def header(self, ns: int, frame: str) -> None:
        self.time(ns)
        self.string(frame)

    def pose(self, x: float, y: float, yaw: float) -> None:
        """geometry_msgs/Pose of a planar pose (a rotation about z)."""
        self.f64(x, y, 0.0, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def _relative(base: Pose, pose: Pose) -> Pose:
    """``pose`` in the frame of ``base``."""
    dx, dy = pose.x - base.x, pose.y - base.y
    c, s = math.cos(base.yaw), math.sin(base.yaw)
    return Pose(c * dx + s * dy, -s * dx + c * dy, math.remainder(pose.yaw - base.yaw, math.tau))


class McapLog:
    """Writes the MCAP log of one simulation; a step observer of the loop
    (:attr:`mrexplore.sim.loop.Simulation.observers`) that only reads the simulation.

    Args:
        sim: the simulation, before its first step.
        file: the pending output file (committed on :meth:`finish`).
    """

    def __init__(self, sim: Simulation, file: PendingFile):
        from mcap.writer import CompressionType, Writer

        self.file = file
        self.stream = open(file.temp, "wb")  # noqa: SIM115 -- open for the whole run
        self.writer = Writer(self.stream, compression=CompressionType.ZSTD)
        self.writer.start(profile="ros2", library=f"mrexplore {__version__}")
        self.writer.add_metadata("mrexplore", {"version": __version__,
                                               "scenario": json.dumps(sim.scenario.to_dict(), default=str)})
        self.schemas: dict[str, int] = {}
        self.channels: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        n = len(sim.robots)
        self.starts = list(sim.starts)
        self.offset_x = float(sim.scenario.lidar.offset_x)
        self.range_min = float(sim.scenario.lidar.range_min)
        self.range_max = float(sim.scenario.lidar.range_max)
        self.last: dict[tuple[str, int], Any] = {}  # what was last written, per (kind, robot)
        self.goal_ids = [0] * n

    # -- channels ---------------------------------------------------------------------------
    def _write(self, topic: str, datatype: str, ns: int, cdr: Cdr) -> None:
        if datatype not in self.schemas:
            self.schemas[datatype] = self.writer.register_schema(datatype, "ros2msg",
                                                                 msgdef(datatype).encode())
        if topic not in self.channels:
            self.channels[topic] = self.writer.register_channel(topic, "cdr", self.schemas[datatype])
        self.counts[topic] = self.counts.get(topic, 0) + 1
        self.writer.add_message(self.channels[topic], log_time=ns, data=bytes(cdr.buf),
                                publish_time=ns, sequence=self.counts[topic])

    def _changed(self, kind: str, index: int, value: Any, same=lambda a, b: a is b) -> bool:
        key = (kind, index)
        if key in self.last and same(self.last[key], value):
            return False
        self.last[key] = value
        return True

    # -- the messages -----------------------------------------------------------------------
    def _grid(self, topic: str, ns: int, grid: np.ndarray, spec: GridSpec) -> None:
        c = Cdr()
        c.header(ns, WORLD_FRAME)
        c.time(ns)  # map_load_time
        c.f32(spec.resolution)
        c.u32(spec.cols)
        c.u32(spec.rows)
        c.pose(spec.origin_x, spec.origin_y, 0.0)
        c.array(grid.ravel(), "i1")  # row 0 is the bottom row, at the origin, as in ROS
        self._write(topic, "nav_msgs/OccupancyGrid", ns, c)

    def _transforms(self, ns: int, sim: Simulation) -> None:
        frames = []
        for i, robot in enumerate(sim.robots):
            ns_frame = f"robot_{i + 1}"
            start = self.starts[i]
            frames += [(WORLD_FRAME, f"{ns_frame}/odom", start),
                       (f"{ns_frame}/odom", f"{ns_frame}/base_link", _relative(start, robot.pose)),
                       (f"{ns_frame}/base_link", f"{ns_frame}/base_laser_link", Pose(self.offset_x, 0.0))]
        c = Cdr()
        c.u32(len(frames))
        for parent, child, p in frames:
            c.header(ns, parent)
            c.string(child)
            c.pose(p.x, p.y, p.yaw)  # Transform: translation, rotation, laid out as a Pose
        self._write("/tf", "tf2_msgs/TFMessage", ns, c)

    def _scan(self, topic: str, ns: int, robot: Any, frame: str) -> None:
        scan = robot.scan
        n = len(scan.angles)
        first = math.remainder(float(scan.angles[0]) - robot.pose.yaw, math.tau)
        step = float(scan.angles[-1] - scan.angles[0]) / (n - 1) if n > 1 else 0.0
        c = Cdr()
        c.header(ns, frame)
        c.f32(first, first + step * (n - 1), step, 0.0, 0.0, self.range_min, self.range_max)
        c.array(scan.ranges, "f4")  # inf: no return (REP 117)
        c.array(np.empty(0), "f4")  # no intensities
        self._write(topic, "sensor_msgs/LaserScan", ns, c)

    def _plan(self, topic: str, ns: int, path: np.ndarray | None) -> None:
        c = Cdr()
        c.header(ns, WORLD_FRAME)
        points = np.empty((0, 2)) if path is None else path
        c.u32(len(points))
        for x, y in points:
            c.header(ns, WORLD_FRAME)
            c.pose(float(x), float(y), 0.0)
        self._write(topic, "nav_msgs/Path", ns, c)

    def _goal(self, topic: str, ns: int, goal: tuple[float, float]) -> None:
        c = Cdr()
        c.header(ns, WORLD_FRAME)
        c.pose(goal[0], goal[1], 0.0)
        self._write(topic, "geometry_msgs/PoseStamped", ns, c)

    def _status(self, topic: str, ns: int, index: int, status: GoalStatus) -> None:
        c = Cdr()
        c.header(ns, "")
        if status == GoalStatus.NONE:
            c.u32(0)
        else:
            c.u32(1)
            c.time(self.last[("goal_stamp", index)])
            c.string(f"robot_{index + 1}/goal_{self.goal_ids[index]}")
            c.u8(ACTIONLIB_STATUS[status])
            c.string(status.value)
        self._write(topic, "actionlib_msgs/GoalStatusArray", ns, c)

    # -- the observer -----------------------------------------------------------------------
    def __call__(self, sim: Simulation, t: float) -> None:
        ns = round(t * 1e9)
        self._transforms(ns, sim)
        for i, robot in enumerate(sim.robots):
            names = topics(i + 1)
            if self._changed("map", i, robot.belief.published):
                self._grid(names["map"], ns, robot.belief.published, robot.belief.published_spec)
            if robot.scan is not None and robot.scan_at == t and self._changed("scan", i, robot.scan):
                self._scan(names["scan"], ns, robot, f"robot_{i + 1}/base_laser_link")
            self._navigation(sim, i, ns, names)
        if self._changed("merged", 0, sim.merged):
            self._grid("/merged_map", ns, np.asarray(sim.merged), sim.merged_spec)

    def _navigation(self, sim: Simulation, i: int, ns: int, names: dict[str, str]) -> None:
        """Robot ``i``'s goal, plan and status messages, each when it changed."""
        nav = sim.robots[i].nav
        # a new goal: another point, or the same point sent again (the one under way preempted)
        preempted = any(status == GoalStatus.PREEMPTED
                        for _, status in nav.results[self.last.get(("results", i), 0):])
        self.last[("results", i)] = len(nav.results)
        if nav.goal is not None and (nav.goal != self.last.get(("goal", i)) or preempted):
            self.goal_ids[i] += 1
            self.last[("goal_stamp", i)] = ns
            self._goal(names["goal"], ns, nav.goal)
        self.last[("goal", i)] = nav.goal
        plan = self.last.get(("plan", i))
        if nav.path is not None and nav.path is not plan:
            self._plan(names["plan"], ns, nav.path)
            self.last[("plan", i)] = nav.path
        elif nav.goal is None and plan is not None:  # no goal: the plan shown is cleared
            self._plan(names["plan"], ns, None)
            self.last[("plan", i)] = None
        if self._changed("status", i, (self.goal_ids[i], nav.status), lambda a, b: a == b):
            self._status(names["status"], ns, i, nav.status)

    def finish(self) -> None:
        """End the log and put it in place."""
        self.writer.finish()
        self.stream.close()
        self.file.commit()

    def abort(self) -> None:
        """Close the log and remove it (the target is left as it was)."""
        if not self.stream.closed:
            self.stream.close()
        self.file.discard()
