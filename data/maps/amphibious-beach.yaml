# A beach and a lagoon, in metres. Land below the shoreline (sand, where the robot
# crawls), water above it; rocks stand on the beach and in the water.
# The shortest path runs diagonally across the sand; the fastest one leaves the
# sand early and swims (see scenarios/amphibious-beach.yaml).
bounds: [0.0, 0.0, 4.0, 3.0]
obstacles:
  - [[1.3, 0.45], [1.75, 0.35], [1.85, 0.8], [1.4, 0.9]]        # a rock on the beach
  - [[2.55, 1.7], [3.0, 1.6], [3.1, 2.05], [2.65, 2.15]]         # a rock in the lagoon
  - [[0.75, 2.1], [1.1, 2.0], [1.2, 2.35], [0.85, 2.45]]         # a rock near the far shore
start: [0.35, 0.35]
goal: [3.6, 2.55]
water:
  - [[0.0, 1.35], [1.6, 1.2], [2.6, 1.05], [4.0, 0.95], [4.0, 3.0], [0.0, 3.0]]
