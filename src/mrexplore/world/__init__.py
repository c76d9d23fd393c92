"""Truth: the ground-truth worlds, map_server files and start poses.

Only the simulator (:mod:`mrexplore.sim`) and the evaluator read what is here; nothing that
robots or strategies run imports it.
"""

from mrexplore.world.builtin import BUILTIN_WORLDS, World, list_worlds, load_world, world_stats
from mrexplore.world.mapserver import read_map_yaml, write_map
from mrexplore.world.starts import parse_poses, resolve_starts

__all__ = ["BUILTIN_WORLDS", "World", "list_worlds", "load_world", "parse_poses", "read_map_yaml",
           "resolve_starts", "world_stats", "write_map"]
