"""ROS 2 message definitions (``ros2msg`` text) of the messages the MCAP log writes.

Each definition is the type's own ``.msg`` text followed by the definitions it uses, each after a
line of 80 ``=`` and ``MSG: package/Type``: the layout rosbag2's MCAP storage plugin writes, which
Foxglove, ``ros2 bag`` and :mod:`mcap_ros2` read. The texts follow ROS 2 Humble's
``common_interfaces`` (``std_msgs``, ``geometry_msgs``, ``nav_msgs``, ``sensor_msgs``,
``actionlib_msgs``), ``geometry2`` (``tf2_msgs``) and ``rcl_interfaces`` (``builtin_interfaces``),
comments and default values left out.
"""

from __future__ import annotations

_SEPARATOR = "=" * 80

# package/Type -> (own fields, the types those fields use)
_FIELDS: dict[str, tuple[str, tuple[str, ...]]] = {
    "builtin_interfaces/Time": ("int32 sec\nuint32 nanosec", ()),
    "std_msgs/Header": ("builtin_interfaces/Time stamp\nstring frame_id", ("builtin_interfaces/Time",)),
    "std_msgs/String": ("string data", ()),
    "geometry_msgs/Point": ("float64 x\nfloat64 y\nfloat64 z", ()),
    "geometry_msgs/Vector3": ("float64 x\nfloat64 y\nfloat64 z", ()),
    "geometry_msgs/Quaternion": ("float64 x\nfloat64 y\nfloat64 z\nfloat64 w", ()),
    "geometry_msgs/Pose": ("Point position\nQuaternion orientation",
                           ("geometry_msgs/Point", "geometry_msgs/Quaternion")),
    "geometry_msgs/PoseStamped": ("std_msgs/Header header\nPose pose",
                                  ("std_msgs/Header", "geometry_msgs/Pose")),
    "geometry_msgs/Transform": ("Vector3 translation\nQuaternion rotation",
                                ("geometry_msgs/Vector3", "geometry_msgs/Quaternion")),
    "geometry_msgs/TransformStamped": ("std_msgs/Header header\nstring child_frame_id\nTransform transform",
                                       ("std_msgs/Header", "geometry_msgs/Transform")),
    "tf2_msgs/TFMessage": ("geometry_msgs/TransformStamped[] transforms",
                           ("geometry_msgs/TransformStamped",)),
    "nav_msgs/MapMetaData": ("builtin_interfaces/Time map_load_time\nfloat32 resolution\nuint32 width\n"
                             "uint32 height\ngeometry_msgs/Pose origin",
                             ("builtin_interfaces/Time", "geometry_msgs/Pose")),
    "nav_msgs/OccupancyGrid": ("std_msgs/Header header\nMapMetaData info\nint8[] data",
                               ("std_msgs/Header", "nav_msgs/MapMetaData")),
    "nav_msgs/Path": ("std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses",
                      ("std_msgs/Header", "geometry_msgs/PoseStamped")),
    "sensor_msgs/LaserScan": ("std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\n"
                              "float32 angle_increment\nfloat32 time_increment\nfloat32 scan_time\n"
                              "float32 range_min\nfloat32 range_max\nfloat32[] ranges\n"
                              "float32[] intensities", ("std_msgs/Header",)),
    "actionlib_msgs/GoalID": ("builtin_interfaces/Time stamp\nstring id", ("builtin_interfaces/Time",)),
    "actionlib_msgs/GoalStatus": ("GoalID goal_id\nuint8 status\nuint8 PENDING = 0\nuint8 ACTIVE = 1\n"
                                  "uint8 PREEMPTED = 2\nuint8 SUCCEEDED = 3\nuint8 ABORTED = 4\n"
                                  "uint8 REJECTED = 5\nuint8 PREEMPTING = 6\nuint8 RECALLING = 7\n"
                                  "uint8 RECALLED = 8\nuint8 LOST = 9\nstring text",
                                  ("actionlib_msgs/GoalID",)),
    "actionlib_msgs/GoalStatusArray": ("std_msgs/Header header\nGoalStatus[] status_list",
                                       ("std_msgs/Header", "actionlib_msgs/GoalStatus")),
}


def _uses(name: str) -> list[str]:
    """Every type ``name`` uses, directly or not, each once, depth first."""
    seen: list[str] = []

    def visit(n: str) -> None:
        for used in _FIELDS[n][1]:
            if used not in seen:
                seen.append(used)
                visit(used)

    visit(name)
    return seen


def msgdef(name: str) -> str:
    """The ``ros2msg`` schema text of ``name`` (``package/Type``) with its dependencies.

    >>> msgdef("geometry_msgs/Pose").splitlines()[3:5]
    ['MSG: geometry_msgs/Point', 'float64 x']
    """
    parts = [_FIELDS[name][0]]
    parts += [f"{_SEPARATOR}\nMSG: {used}\n{_FIELDS[used][0]}" for used in _uses(name)]
    return "\n".join(parts) + "\n"


MESSAGE_TYPES: tuple[str, ...] = tuple(_FIELDS)
