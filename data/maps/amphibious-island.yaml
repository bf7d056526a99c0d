# A beach, a lagoon and an island, in metres. The robot starts on the beach at the
# left and must swim to the island; the goal is on the island. The lagoon is given
# as four overlapping water polygons around the island, merged into one water
# region with the island as a hole. Rocks stand in the water and on the island.
bounds: [0.0, 0.0, 4.0, 3.0]
obstacles:
  - [[1.45, 1.25], [1.8, 1.2], [1.85, 1.55], [1.5, 1.6]]          # a rock in the lagoon
  - [[2.9, 1.9], [3.2, 1.85], [3.25, 2.15], [2.95, 2.2]]          # a rock on the island
start: [0.35, 0.6]
goal: [3.35, 1.4]
water:
  - [[1.0, 0.0], [2.3, 0.0], [2.3, 3.0], [1.0, 3.0]]              # lagoon west of the island
  - [[2.2, 0.0], [4.0, 0.0], [4.0, 0.7], [2.2, 0.7]]              # south of the island
  - [[2.2, 2.5], [4.0, 2.5], [4.0, 3.0], [2.2, 3.0]]              # north of the island
  - [[3.8, 0.6], [4.0, 0.6], [4.0, 2.6], [3.8, 2.6]]              # east of the island
