"""Min-max multi-robot open tours: exact for a few nodes (subset dynamic programming), a local-search
heuristic otherwise.

The problem: ``m`` robots start at their own start nodes and together must visit every one of ``K``
nodes; a robot's path is open (it need not return); minimise the longest path. Distances are any
non-negative matrix (here: path lengths on the planner's grid, so the triangle inequality holds).

* :func:`exact_minmax` is Held-Karp per robot (the shortest open path from its start through every
  subset, ``O(2^K K^2)``) and a subset partition over the robots (``O(m 3^K)``): optimal, for K up
  to about 12.
* :func:`heuristic_minmax` builds routes by min-max cheapest insertion, then improves them with 2-opt
  inside a route and relocation of nodes between routes, until no move shortens the longest route
  (ties: the total length). Deterministic. No optimality guarantee; the gap to :func:`exact_minmax`
  on small cases is measured in ``docs/bound.md`` and tested.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

EXACT_MAX_NODES = 10  # 3^10 * m subset pairs and 2^10 * 10^2 DP steps: well under a second


@dataclass(frozen=True)
class Tours:
    """Routes of a min-max open tour.

    Attributes:
        routes: per robot, the node indices (0..K-1) in visiting order (may be empty).
        lengths: per robot, the path length from its start through its route [distance units].
        exact: whether the routes are proven optimal.
    """

    routes: tuple[tuple[int, ...], ...]
    lengths: tuple[float, ...]
    exact: bool

    @property
    def makespan(self) -> float:
        return max(self.lengths) if self.lengths else 0.0


def route_length(start_dist: np.ndarray, dist: np.ndarray, route: list[int] | tuple[int, ...]) -> float:
    """Length of the open path start -> route[0] -> ... (``start_dist``: (K,), ``dist``: (K, K))."""
    if not route:
        return 0.0
    return float(start_dist[route[0]] + sum(dist[a, b] for a, b in itertools.pairwise(route)))


def solve_minmax(start_dist: np.ndarray, dist: np.ndarray) -> Tours:
    """Exact when there are at most :data:`EXACT_MAX_NODES` nodes, else the heuristic.

    Args:
        start_dist: float (m, K) distance from each robot's start to each node.
        dist: float (K, K) node-to-node distances.
    """
    if start_dist.shape[1] == 0:  # nothing to visit
        return Tours(tuple(() for _ in start_dist), tuple(0.0 for _ in start_dist), exact=True)
    if start_dist.shape[1] <= EXACT_MAX_NODES:
        return exact_minmax(start_dist, dist)
    return heuristic_minmax(start_dist, dist)


def _held_karp(start: np.ndarray, dist: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """best[S, j]: shortest open path from the start through subset S ending at j; and parents."""
    k = len(start)
    best = np.full((1 << k, k), np.inf)
    parent = np.full((1 << k, k), -1, dtype=np.int64)
    for j in range(k):
        best[1 << j, j] = start[j]
    for subset in range(1, 1 << k):
        for j in range(k):
            if not subset >> j & 1 or not np.isfinite(best[subset, j]):
                continue
            value = best[subset, j] + dist[j]  # extend the path ending at j by each node
            for n in range(k):
                if subset >> n & 1:
                    continue
                grown = subset | 1 << n
                if value[n] < best[grown, n]:
                    best[grown, n], parent[grown, n] = value[n], j
    return best, parent


def _path_of(parent: np.ndarray, subset: int, end: int) -> tuple[int, ...]:
    path = []
    while end >= 0:
        path.append(end)
        subset, end = subset & ~(1 << end), int(parent[subset, end])
    return tuple(reversed(path))


def exact_minmax(start_dist: np.ndarray, dist: np.ndarray) -> Tours:
    """The optimal min-max open tour (see the module docstring); K small."""
    m, k = start_dist.shape
    full = (1 << k) - 1
    per_robot = [_held_karp(start_dist[r], dist) for r in range(m)]
    cover = [np.concatenate([[0.0], b[1:].min(axis=1)]) for b, _ in per_robot]  # cost of subset
    # team[r][S]: min over splitting S among robots 0..r of the longest path
    team = [cover[0]]
    choice = [np.arange(1 << k)]  # the subset robot r takes
    for r in range(1, m):
        prev, best, took = team[-1], np.full(1 << k, np.inf), np.zeros(1 << k, dtype=np.int64)
        for subset in range(1 << k):
            sub = subset
            while True:  # every sub-subset robot r could take
                value = max(cover[r][sub], prev[subset & ~sub])
                if value < best[subset]:
                    best[subset], took[subset] = value, sub
                if sub == 0:
                    break
                sub = (sub - 1) & subset
        team.append(best)
        choice.append(took)
    routes: list[tuple[int, ...]] = [()] * m
    left = full
    for r in range(m - 1, -1, -1):
        mine = int(choice[r][left]) if r else left
        if mine:
            b, parent = per_robot[r]
            routes[r] = _path_of(parent, mine, int(np.argmin(b[mine])))
        left &= ~mine
    lengths = tuple(route_length(start_dist[r], dist, routes[r]) for r in range(m))
    return Tours(tuple(routes), lengths, exact=True)


def _score(lengths: list[float]) -> tuple[float, float]:
    return (max(lengths), sum(lengths))


def _better(a: tuple[float, float], b: tuple[float, float]) -> bool:
    """``a`` shortens the longest route, or keeps it and shortens the total."""
    return a[0] < b[0] - 1e-9 or (a[0] <= b[0] + 1e-9 and a[1] < b[1] - 1e-9)


def _two_opt(start: np.ndarray, dist: np.ndarray, route: list[int]) -> list[int]:
    """Reverse segments of one open route while that shortens it."""
    best, improved = route_length(start, dist, route), True
    while improved:
        improved = False
        for i in range(len(route) - 1):
            for j in range(i + 1, len(route)):
                cand = route[:i] + route[i:j + 1][::-1] + route[j + 1:]
                length = route_length(start, dist, cand)
                if length < best - 1e-9:
                    route, best, improved = cand, length, True
    return route


def _insert_best(start_dist, dist, routes, lengths, node):
    """The (score, robot, position) of the best insertion of ``node``."""
    best = None
    for r, route in enumerate(routes):
        for pos in range(len(route) + 1):
            cand = route[:pos] + [node] + route[pos:]
            trial = lengths.copy()
            trial[r] = route_length(start_dist[r], dist, cand)
            key = (_score(trial), r, pos)
            if best is None or key < best:
                best = key
    return best


def _construct(start_dist, dist, order) -> list[list[int]]:
    """Insert the nodes one by one in ``order``, each where the longest route grows least;
    ``order`` None: each time the node whose best insertion is cheapest."""
    m, k = start_dist.shape
    routes: list[list[int]] = [[] for _ in range(m)]
    lengths = [0.0] * m
    todo = list(range(k)) if order is None else list(order)
    while todo:
        if order is None:
            (_, r, pos), node = min((_insert_best(start_dist, dist, routes, lengths, n), n)
                                    for n in todo)
        else:
            node = todo[0]
            _, r, pos = _insert_best(start_dist, dist, routes, lengths, node)
        routes[r].insert(pos, node)
        lengths[r] = route_length(start_dist[r], dist, routes[r])
        todo.remove(node)
    return routes


def _improve(start_dist, dist, routes: list[list[int]]) -> list[list[int]]:
    """2-opt every route, then move single nodes (to any route and position) while that helps."""
    m = len(routes)
    improved = True
    while improved:
        improved = False
        routes = [_two_opt(start_dist[r], dist, routes[r]) for r in range(m)]
        lengths = [route_length(start_dist[r], dist, routes[r]) for r in range(m)]
        current = _score(lengths)
        for r in sorted(range(m), key=lambda i: -lengths[i]):  # the long routes first
            for i, node in enumerate(routes[r]):
                rest = routes[r][:i] + routes[r][i + 1:]
                trial = lengths.copy()
                trial[r] = route_length(start_dist[r], dist, rest)
                saved, routes[r] = routes[r], rest
                score, to, pos = _insert_best(start_dist, dist, routes, trial, node)
                routes[r] = saved
                if _better(score, current):
                    routes[r] = rest
                    routes[to].insert(pos, node)
                    improved = True
                    break
            if improved:
                break
    return routes


def heuristic_minmax(start_dist: np.ndarray, dist: np.ndarray, restarts: int = 16) -> Tours:
    """Min-max insertion (cheapest-first, then ``restarts`` seeded random orders), each improved
    by 2-opt and node relocation; the best result. Deterministic."""
    m, k = start_dist.shape
    rng = np.random.default_rng(0)  # fixed: the same instance always gets the same tours
    orders = [None] + [rng.permutation(k) for _ in range(restarts)]
    best: tuple[tuple[float, float], list[list[int]]] | None = None
    for order in orders:
        routes = _improve(start_dist, dist, _construct(start_dist, dist, order))
        score = _score([route_length(start_dist[r], dist, routes[r]) for r in range(m)])
        if best is None or _better(score, best[0]):
            best = (score, routes)
    assert best is not None
    routes = best[1]
    lengths = tuple(route_length(start_dist[r], dist, routes[r]) for r in range(m))
    return Tours(tuple(tuple(r) for r in routes), lengths, exact=False)
