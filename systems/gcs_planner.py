"""The ``gcs`` planner: Drake's GraphOfConvexSets over the MAKLINK convex cells.

Not a LeafSystem: the Drake-backed planner that :class:`PlannerSystem` and
``scripts/plan.py`` use for ``--planner gcs`` (``planning/`` must not import
Drake, so the planner registers itself with ``planning.planners`` on import).

Formulation (Marcucci et al., "Shortest paths in graphs of convex sets", 2024):
one vertex per MAKLINK cell (its convex polygon as an HPolyhedron), plus the
points S and T. Two cells that share a free link are joined both ways; S joins
the cells it lies in, and the cells T lies in join T. Each vertex v carries a
point x_v in its set; an edge u -> v costs ||x_u - x_v|| and requires x_v to lie
in u's set too, i.e. on the link between the cells. Consecutive points then lie
in one convex cell, so every segment is collision-free, and because the cells
tile free space the optimum is the exact shortest path. Drake solves the
convex relaxation and rounds it (up to ``max_rounded_paths`` paths).

On a map with water the graph is the terrain graph of :mod:`planning.terrain`:
its cells are convex and each lies in one terrain, so an edge u -> v costs
||x_u - x_v|| / speed(terrain of u), plus the crossing time when u and v lie in
different terrains, and the program is exact for the weighted-region (travel
time) problem up to the rounding.
"""

import logging

import numpy as np
from pydrake.geometry.optimization import (
    GraphOfConvexSets,
    GraphOfConvexSetsOptions,
    HPolyhedron,
    Point,
    VPolytope,
)
from pydrake.solvers import (
    Binding,
    Constraint,
    Cost,
    L2NormCost,
    LinearConstraint,
    LinearCost,
    LinearEqualityConstraint,
)
from shapely.geometry import Point as ShapelyPoint

from planning.errors import NoPathError, PlanningError
from planning.maklink import MaklinkGraph
from planning.planners import register_planner

# Drake logs each rounding step at INFO; keep the planners' output quiet.
logging.getLogger("drake").setLevel(logging.WARNING)


def _cell_polyhedron(cell) -> HPolyhedron:
    vertices = np.asarray(cell.exterior.coords)[:-1].T  # 2 x k
    return HPolyhedron(VPolytope(vertices))


def plan_gcs(graph: MaklinkGraph, max_rounded_paths: int = 10
             ) -> tuple[np.ndarray, float, list[int]]:
    """Shortest path from S to T through the MAKLINK cells.

    Returns:
        (points from S to T [m], length [m], 0-based indices of the links crossed).

    Raises:
        NoPathError: when no path exists or the solver finds none.
    """
    start = np.asarray(graph.cspace.map.start, dtype=float)
    goal = np.asarray(graph.cspace.map.goal, dtype=float)
    gcs = GraphOfConvexSets()
    cells = [gcs.AddVertex(_cell_polyhedron(c), f"cell{k}") for k, c in enumerate(graph.cells)]
    polyhedra = [v.set() for v in cells]
    source = gcs.AddVertex(Point(start), "S")
    target = gcs.AddVertex(Point(goal), "T")
    travel = getattr(graph, "cost", None)
    weighted = travel is not None and not travel.uniform
    in_water = getattr(graph, "cell_in_water", None)
    vertex_cell = {v.id(): k for k, v in enumerate(cells)}

    def weight(u) -> float:
        k = vertex_cell.get(u.id())
        return 1.0 if not weighted or k is None else travel.weight(in_water[k])

    difference = np.hstack([np.eye(2), -np.eye(2)])
    link_between: dict[tuple[int, int], int] = {}

    def connect(u, v, u_set):
        edge = gcs.AddEdge(u, v)
        cost = L2NormCost(weight(u) * difference, np.zeros(2))
        edge.AddCost(Binding[Cost](cost, np.concatenate([edge.xu(), edge.xv()])))
        ku, kv = vertex_cell.get(u.id()), vertex_cell.get(v.id())
        if weighted and ku is not None and kv is not None and in_water[ku] != in_water[kv]:
            crossing = LinearCost(np.zeros(2), travel.crossing_time)
            edge.AddCost(Binding[Cost](crossing, edge.xv()))
        if isinstance(u_set, HPolyhedron):
            A, b = u_set.A(), u_set.b()
            constraint = LinearConstraint(A, np.full(len(b), -np.inf), b)
        else:  # the source point
            constraint = LinearEqualityConstraint(np.eye(2), start)
        edge.AddConstraint(Binding[Constraint](constraint, edge.xv()))
        return edge

    for k, (a, b) in enumerate(c for c in graph.link_cells):
        if len((a, b)) == 2 and a != b:
            connect(cells[a], cells[b], polyhedra[a])
            connect(cells[b], cells[a], polyhedra[b])
            link_between[(a, b)] = link_between[(b, a)] = k
    start_cells = [k for k, c in enumerate(graph.cells) if c.covers(ShapelyPoint(start))]
    goal_cells = [k for k, c in enumerate(graph.cells) if c.covers(ShapelyPoint(goal))]
    if not start_cells or not goal_cells:
        raise NoPathError("no collision-free path joins the start and the goal")
    for k in start_cells:
        connect(source, cells[k], None)
    for k in goal_cells:
        connect(cells[k], target, polyhedra[k])

    options = GraphOfConvexSetsOptions()
    options.convex_relaxation = True
    options.preprocessing = True
    options.max_rounded_paths = max_rounded_paths
    result = gcs.SolveShortestPath(source, target, options)
    if not result.is_success():
        raise NoPathError("no collision-free path joins the start and the goal (GCS found none)")
    edges = gcs.GetSolutionPath(source, target, result)
    points = [start] + [np.asarray(result.GetSolution(e.xv())) for e in edges]
    names = [e.v().name() for e in edges]
    order = [int(n[4:]) for n in names if n.startswith("cell")]
    route = [link_between[(a, b)] for a, b in zip(order[:-1], order[1:])]
    path = [points[0]]
    for p in points[1:]:
        if np.linalg.norm(p - path[-1]) > 1e-6:  # solver tolerance
            path.append(p)
    path = np.array(path)
    length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    return path, length, route


def _planner(graph: MaklinkGraph, options: dict) -> tuple[np.ndarray, float, list[int]]:
    unknown = sorted(set(options) - {"max_rounded_paths"})
    if unknown:
        raise PlanningError(f"{unknown[0]}: unknown gcs option; known: max_rounded_paths")
    return plan_gcs(graph, **options)


register_planner("gcs", _planner)
