"""Path planning for the amphibious sphere: pure Python, numpy and shapely (no Drake).

Modules, in pipeline order:
  maps        -- map files (YAML, metres), validation, configuration space (robot radius).
  maklink     -- MAKLINK free links, their convex cells and the network graph.
  graph_search-- Dijkstra over a weighted graph.
  visibility  -- exact Euclidean shortest path (visibility graph + Dijkstra).
  aco         -- the paper's traditional and improved ant colony optimisers.
  planners    -- one entry point, `plan(map, planner=...)`, for every planner name.
  tour        -- the order of a mission's targets: nearest, the colonies, Held-Karp.
  mission     -- multi-target missions: the leg matrix, the order, the joined path.
  random_maps -- a seeded generator of random polygon maps for tests and benchmarks.
"""
