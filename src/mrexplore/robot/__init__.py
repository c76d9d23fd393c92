"""Belief: what one robot knows and does with it. Mapping, merging, frontiers, planning,
navigation and goal statuses.

Nothing here imports :mod:`mrexplore.world` or :mod:`mrexplore.sim`: a robot only sees its scans.
"""
