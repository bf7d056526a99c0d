"""Exact Euclidean shortest collision-free path: visibility graph + Dijkstra.

The shortest path among polygonal obstacles bends only at reflex vertices of
free space (convex obstacle corners), so the graph's nodes are those vertices
plus S and T. Two nodes are joined when the segment between them lies in the
closed free space: touching obstacle boundaries is allowed. The test uses free
space grown by 1e-9 m so that segments grazing a vertex are not lost to rounding.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from planning.graph_search import dijkstra
from planning.maklink import free_space_corners
from planning.maps import ConfigurationSpace

_GRAZE = 1e-9  # [m]


def visibility_nodes(cspace: ConfigurationSpace) -> np.ndarray:
    """Reflex vertices of free space, then S, then T, as an (k + 2) x 2 array [m]."""
    reflex = [c.xy for c in free_space_corners(cspace.free) if c.span > math.pi + 1e-9]
    reflex = np.unique(np.array(reflex).reshape(-1, 2), axis=0)
    return np.vstack([reflex, cspace.map.start, cspace.map.goal])


def visibility_graph(cspace: ConfigurationSpace) -> tuple[np.ndarray, dict[int, dict[int, float]]]:
    """The visibility graph: (node positions, adjacency with Euclidean weights)."""
    nodes = visibility_nodes(cspace)
    grown = cspace.free.buffer(_GRAZE, join_style="mitre")
    shapely.prepare(grown)
    i, j = np.triu_indices(len(nodes), k=1)
    segments = shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1))
    visible = shapely.covers(grown, segments)
    adjacency: dict[int, dict[int, float]] = {k: {} for k in range(len(nodes))}
    for a, b in zip(i[visible], j[visible]):
        w = float(np.linalg.norm(nodes[a] - nodes[b]))
        adjacency[int(a)][int(b)] = w
        adjacency[int(b)][int(a)] = w
    return nodes, adjacency


def shortest_path(cspace: ConfigurationSpace) -> tuple[np.ndarray, float]:
    """The exact shortest path from S to T: (points from S to T [m], length [m]).

    Raises:
        NoPathError: when the goal cannot be reached.
    """
    nodes, adjacency = visibility_graph(cspace)
    n = len(nodes)
    order, length = dijkstra(adjacency, n - 2, n - 1)
    return nodes[order], length
