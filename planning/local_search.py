"""Ant colonies with local search, and route choice among the k shortest routes.

``AcoParameters.local_search`` (``--local-search`` of ``scripts/plan.py``,
``planner.aco.local_search`` in scenarios):

- ``none``: the paper's colonies, unchanged.
- ``best``: the colony runs as in the paper; its final best walk is then polished
  to the continuous optimum on the links of its route (:func:`planning.polish.polish`).
- ``iteration``: in every iteration the best walk is polished, and the grid point
  nearest each polished crossing gets the deposit of :data:`ELITE_WEIGHT` ants of
  the polished length (eq. 11), in the same global update as the ants' own
  deposits, so the colony learns from the polished walk. The final best walk is
  polished as for ``best``.

``AcoParameters.routes`` = k > 1 (``--routes K``): the shortest routes of the
network graph (Yen's algorithm over the link-midpoint graph, the Dijkstra route
first) are each reduced to links the walk crosses (:func:`planning.polish.crossed_route`;
a link a route only touches never helps) and polished, until k routes with
distinct polished walks are found (see :func:`candidate_routes`); the colony then
runs on the route with the shortest polished walk. Polishing a route costs a fraction of
a millisecond, a colony run a hundred or more, so route choice is nearly free.

Decisions, recorded here and in the README:

- For the uniform cost the polish (the funnel) is exact, so its result does not
  depend on the walk it starts from; in ``iteration`` mode it is computed once
  per run and reused every iteration. With a cost that needs the descent, each
  iteration's walk is polished from where it is.
- The result is never longer than the colony's grid walk (the better of the two
  is kept; with the exact funnel the polished walk always wins).
- ``routes`` > 1 needs a local search: the routes are compared by polished length.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import Any

import numpy as np

from planning.aco import AcoParameters, AcoResult, optimise_route
from planning.graph_search import dijkstra, shortest_simple_paths
from planning.maklink import MaklinkGraph
from planning.polish import Polished, crossed_route, polish

#: How many ants' deposit the polished walk of an iteration adds (``iteration`` mode).
#: Ours: one ant's, the weight of an elitist ant in Dorigo's elitist ant system with e = 1.
ELITE_WEIGHT = 1.0
#: Route choice looks at most this many network-graph routes per route asked for.
RAW_ROUTES_PER_ROUTE = 8


@dataclasses.dataclass
class RouteCandidate:
    """A route of the network graph and its polished walk.

    Attributes:
        route: 0-based link indices from S to T (links only touched removed).
        graph_length: its length over the link midpoints [m] (before removal).
        polished: the polished walk over it.
    """

    route: list[int]
    graph_length: float
    polished: Polished


@dataclasses.dataclass
class ColonyPlan:
    """An ant colony's result with local search.

    Attributes:
        route: 0-based link indices of the route the colony ran on.
        colony: the colony's own result (its grid walk, history, ...).
        path: the final walk S, P_1..P_d, T [m] (polished unless the grid walk is shorter).
        length: its cost (length [m] for the uniform cost).
        gammas: Gamma of each link of the final walk.
        method: how the final walk was polished (``funnel``, ``descent``), or ``grid``.
        candidates: the routes compared, best first (one entry when routes = 1).
    """

    route: list[int]
    colony: AcoResult
    path: np.ndarray
    length: float
    gammas: list[float]
    method: str
    candidates: list[RouteCandidate]


def _ends(graph: MaklinkGraph) -> tuple[np.ndarray, np.ndarray]:
    return (np.asarray(graph.nodes[graph.start_node], float),
            np.asarray(graph.nodes[graph.goal_node], float))


def candidate_routes(graph: MaklinkGraph, k: int, cost: Any = None) -> list[RouteCandidate]:
    """Up to k distinct routes of the network graph, polished, best first.

    With k = 1: the Dijkstra route as it is. With k > 1: the simple routes of
    the network graph shortest first (Yen), each reduced to the links it crosses;
    a route is kept when its polished walk differs from every kept one (by more
    than 1e-9 relative in cost: routes through the same gaps between the same
    obstacles pull taut to the same walk, so they count once). Stops at k kept
    routes, or after :data:`RAW_ROUTES_PER_ROUTE` x k routes of the graph.

    Raises:
        NoPathError: when no route reaches the goal.
    """
    start, goal = _ends(graph)
    if k == 1:
        order, weight = dijkstra(graph.adjacency, graph.start_node, graph.goal_node)
        route = order[1:-1]
        links = [graph.links[j] for j in route]
        return [RouteCandidate(route, weight, polish(links, start, goal, cost))]
    kept: list[RouteCandidate] = []
    reduced: set[tuple[int, ...]] = set()
    paths = shortest_simple_paths(graph.adjacency, graph.start_node, graph.goal_node)
    for order, weight in itertools.islice(paths, RAW_ROUTES_PER_ROUTE * k):
        route = order[1:-1]
        links = [graph.links[j] for j in route]
        crossed = tuple(route[j] for j in crossed_route(links, start, goal))
        if crossed in reduced:
            continue
        reduced.add(crossed)
        polished = polish([graph.links[j] for j in crossed], start, goal, cost)
        if any(abs(polished.length - c.polished.length) <= 1e-9 * c.polished.length
               for c in kept):
            continue
        kept.append(RouteCandidate(list(crossed), weight, polished))
        if len(kept) == k:
            break
    return sorted(kept, key=lambda c: (c.polished.length, c.graph_length))


def optimise_with_local_search(
    graph: MaklinkGraph,
    parameters: AcoParameters,
    *,
    improved: bool,
    seed: int | np.random.Generator = 0,
    cost: Any = None,
) -> ColonyPlan:
    """Choose the route (``parameters.routes``), run the colony with its local search, polish.

    Args:
        graph: the MAKLINK graph.
        parameters: ant colony parameters; ``local_search`` must not be ``none``.
        improved: the improved colony (eqs. 12-16) if True, else the traditional one.
        seed: seeds the colony.
        cost: None (length) or a cost with ``segment_cost(a, b)`` (see :mod:`planning.polish`).
    """
    if parameters.local_search == "none":
        raise ValueError("local_search: 'none' has no local search; call optimise_route")
    candidates = candidate_routes(graph, parameters.routes, cost)
    best = candidates[0]
    route = best.route
    links = [graph.links[j] for j in route]
    start, goal = _ends(graph)
    exact = cost is None or bool(getattr(cost, "uniform", False))

    elite = None
    if parameters.local_search == "iteration":
        if exact and best.polished.method == "funnel":
            fixed = (list(best.polished.gammas), best.polished.length)

            def elite(_gammas):  # exact: the same optimum from every walk
                return fixed
        else:
            def elite(gammas):
                p = polish(links, start, goal, cost, gammas)
                return list(p.gammas), p.length

    colony = optimise_route(graph, route, parameters, improved=improved, seed=seed, elite=elite,
                            elite_weight=ELITE_WEIGHT)
    final = best.polished if (exact and best.polished.method == "funnel") else polish(
        links, start, goal, cost, colony.gammas)
    grid_cost = colony.length if cost is None else float(sum(
        cost.segment_cost(colony.path[j], colony.path[j + 1]) for j in range(len(colony.path) - 1)))
    if final.length <= grid_cost:
        path, length, gammas, method = final.path, final.length, list(final.gammas), final.method
    else:
        path, length, gammas, method = colony.path, grid_cost, list(colony.gammas), "grid"
    return ColonyPlan(route, colony, np.asarray(path), float(length), [float(g) for g in gammas],
                      method, candidates)
