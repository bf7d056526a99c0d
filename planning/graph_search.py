"""Dijkstra's shortest path over a weighted graph (paper eq. 1).

The graph is an adjacency mapping ``node -> {neighbour: weight}``; a missing
edge has infinite weight, as in eq. 1's ``adjlist``.
"""

from __future__ import annotations

import heapq
from collections.abc import Mapping

from planning.errors import NoPathError


def dijkstra(
    adjacency: Mapping[int, Mapping[int, float]], source: int, target: int
) -> tuple[list[int], float]:
    """Shortest path from ``source`` to ``target``.

    Args:
        adjacency: node -> {neighbour: non-negative edge weight}.
        source: start node.
        target: goal node.

    Returns:
        (nodes from source to target, total weight).

    Raises:
        NoPathError: when the target cannot be reached.
    """
    if source not in adjacency or target not in adjacency:
        raise NoPathError(f"graph has no node {source if source not in adjacency else target}")
    distance = {source: 0.0}
    parent: dict[int, int] = {}
    done: set[int] = set()
    heap = [(0.0, source)]
    while heap:
        d, node = heapq.heappop(heap)
        if node in done:
            continue
        done.add(node)
        if node == target:
            break
        for nbr, w in adjacency[node].items():
            if w < 0:
                raise ValueError(f"edge ({node}, {nbr}): negative weight {w}")
            nd = d + w
            if nd < distance.get(nbr, float("inf")):
                distance[nbr] = nd
                parent[nbr] = node
                heapq.heappush(heap, (nd, nbr))
    if target not in done:
        raise NoPathError("no collision-free path joins the start and the goal")
    path = [target]
    while path[-1] != source:
        path.append(parent[path[-1]])
    path.reverse()
    return path, distance[target]
