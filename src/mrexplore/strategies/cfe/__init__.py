"""CFE, the seed thesis' Coordinated Frontier Exploration, as its code behaves.

``detect`` (frontier cells and centroids), ``filter`` (the walk and the map checks), ``allocate``
(utility, cost and discount), ``strategy`` (the node's loop), ``debug`` (``--debug`` output).
"""

from mrexplore.strategies.cfe.strategy import CFE, CFEParams, params_from_ros_yaml

__all__ = ["CFE", "CFEParams", "params_from_ros_yaml"]
