# The paper's Table I field (the obstacles of paper-experiment-map.yaml, converted
# from centimetres to metres) with six survey targets spread over it: a
# multi-target mission, the paper's future work. The robot starts at the top
# left, visits every target once in any order and ends at the goal. Every target
# keeps at least 0.2 m from the obstacles and the walls, so it is reachable with
# the 0.28 m hull (radius 0.14 m) and a 3 cm planning margin. The top-right one,
# (1.8, 1.8), sits at the end of the corridor between obstacle 2 and the wall,
# which the hull can enter only from the left. All lengths in metres.
bounds: [0.0, 0.0, 2.0, 2.0]      # x_min, y_min, x_max, y_max
obstacles:                        # Table I: obstacles A, B, C, D
  - [[0.50, 1.60], [0.40, 1.40], [0.60, 1.20], [0.80, 1.40]]
  - [[1.00, 1.60], [1.80, 1.60], [1.40, 1.00]]
  - [[0.50, 0.80], [0.50, 0.40], [0.80, 0.30], [0.80, 0.80]]
  - [[1.40, 0.60], [1.20, 0.40], [1.70, 0.40]]
start: [0.20, 1.80]
goal: [1.60, 0.90]
robot_radius: 0.0
targets:                          # in no particular order: the planner orders them
  - [0.25, 1.00]                  # left, between obstacles A and C
  - [1.80, 1.80]                  # top right, end of the corridor above obstacle B
  - [0.25, 0.25]                  # bottom left corner
  - [1.05, 0.95]                  # centre
  - [1.80, 0.20]                  # bottom right corner
  - [1.00, 0.22]                  # bottom, between obstacles C and D
