"""rrt_exploration (Umari & Mukhopadhyay 2017) as its code behaves.

``tree`` (global and local RRT detectors), ``filter`` (mean shift and the validity tests),
``assign`` (the greedy assigner), ``strategy`` (the nodes together), ``debug`` (``--debug``).
"""

from mrexplore.strategies.rrt.strategy import RRTExploration, RRTParams

__all__ = ["RRTExploration", "RRTParams"]
