"""The observation and action spaces of one agent, and the observation in them.

Every bound is finite (Gymnasium's checker asks for it): positions lie within the world's
bounds, offsets within twice its larger side, angles within [-pi, pi]. Values are clipped into
the bounds, which only ever bites on float32 rounding.
"""

from __future__ import annotations

import math

import numpy as np
from gymnasium import spaces

from mrexplore.env.config import EnvConfig
from mrexplore.env.features import CODE_OCCUPIED
from mrexplore.grid import GridSpec

F32 = np.float32


class AgentSpaces:
    """The spaces of one agent of a team of ``n_robots`` on the world of geometry ``world``.

    Observation (a Dict):
        ``map``: uint8 (crop_cells, crop_cells), codes 0 unknown, 1 free, 2 occupied, the robot's
        block at the centre, world-aligned (row 0 south, column 0 west).
        ``pose``: float32 (3,): x [m], y [m], yaw [rad] in the world frame.
        ``teammates``: float32 (n_robots - 1, 3): each teammate's (dx [m], dy [m], dyaw [rad])
        from this robot, in robot-index order (left out for a team of one).
        ``goal``: float32 (3,): (dx [m], dy [m], under way 0/1) of the current goal; zeros
        for none.
        ``frontiers``: float32 (n_frontiers, 3): (dx [m], dy [m], size [cells]) of the offered
        clusters, nearest first; zero rows where fewer are offered.
        ``action_mask``: int8 (n_frontiers + 1,): which actions are valid (``frontier`` only).

    Action: ``Discrete(n_frontiers + 1)`` (0 keeps the goal, ``k`` goes to offered cluster
    ``k - 1``), or for ``point`` a ``Box(-1, 1, (2,))`` offset from the robot in units of half
    the crop's side.
    """

    def __init__(self, config: EnvConfig, world: GridSpec, n_robots: int):
        self.config = config
        x0, x1, y0, y1 = world.bounds
        reach = 2.0 * max(x1 - x0, y1 - y0)
        k = config.n_frontiers
        self.pose_low = np.array([x0, y0, -math.pi], dtype=F32)
        self.pose_high = np.array([x1, y1, math.pi], dtype=F32)
        self.mate_low = np.tile(np.array([-reach, -reach, -math.pi], dtype=F32), (n_robots - 1, 1))
        self.mate_high = -self.mate_low
        self.goal_low = np.array([-reach, -reach, 0.0], dtype=F32)
        self.goal_high = np.array([reach, reach, 1.0], dtype=F32)
        self.front_low = np.tile(np.array([-reach, -reach, 0.0], dtype=F32), (k, 1))
        self.front_high = np.tile(np.array([reach, reach, float(world.rows * world.cols)], dtype=F32),
                                  (k, 1))
        side = config.crop_cells
        parts: dict[str, spaces.Space] = {
            "map": spaces.Box(0, CODE_OCCUPIED, (side, side), dtype=np.uint8),
            "pose": spaces.Box(self.pose_low, self.pose_high, dtype=F32),
        }
        if n_robots > 1:
            parts["teammates"] = spaces.Box(self.mate_low, self.mate_high, dtype=F32)
        parts["goal"] = spaces.Box(self.goal_low, self.goal_high, dtype=F32)
        parts["frontiers"] = spaces.Box(self.front_low, self.front_high, dtype=F32)
        if config.action == "frontier":
            parts["action_mask"] = spaces.Box(0, 1, (k + 1,), dtype=np.int8)
            self.action: spaces.Space = spaces.Discrete(k + 1)
        else:
            self.action = spaces.Box(-1.0, 1.0, (2,), dtype=F32)
        self.observation = spaces.Dict(parts)

    def clip(self, values, low: np.ndarray, high: np.ndarray) -> np.ndarray:
        """``values`` as float32 inside ``[low, high]`` (a new array)."""
        return np.clip(np.asarray(values, dtype=F32).reshape(low.shape), low, high)
