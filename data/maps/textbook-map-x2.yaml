# The paper's simulation map (textbook-map.yaml, Figs. 2-4) scaled x2: a 4 x 4 m pool.
# The original 2 x 2 m map admits a disc of radius 0.09 m at most between its
# obstacles, so the real 0.28 m sphere (hull radius 0.14 m) cannot drive it; the
# closed-loop water scenarios use this copy. The planning reproduction keeps the
# original map. Every coordinate, and the MAKLINK links, are the original's x 2.
# All lengths in metres.
bounds: [0.0, 0.0, 4.0, 4.0]
obstacles:
  - [[0.80, 2.80], [1.20, 3.20], [2.00, 2.80], [1.20, 2.40]]
  - [[1.00, 0.60], [0.60, 0.80], [1.60, 1.60], [2.00, 0.80]]
  - [[2.40, 3.20], [2.80, 2.00], [3.60, 3.40], [3.30, 3.60]]
  - [[2.40, 0.80], [3.40, 0.80], [2.80, 1.60]]
start: [0.40, 3.60]
goal: [3.20, 1.80]
robot_radius: 0.0                 # as the original; closed-loop runs raise it to the hull radius
# The original's MAKLINK free links x 2, in its numbering: entry k is V(k+1).
free_links:
  - [[0.80, 2.80], [0.00, 2.80]]   # V1
  - [[0.80, 2.80], [0.60, 0.80]]   # V2
  - [[1.20, 2.40], [0.60, 0.80]]   # V3
  - [[1.20, 2.40], [1.60, 1.60]]   # V4
  - [[1.60, 1.60], [2.00, 2.80]]   # V5
  - [[2.00, 2.80], [2.40, 3.20]]   # V6
  - [[2.40, 3.20], [1.20, 3.20]]   # V7
  - [[1.20, 3.20], [1.20, 4.00]]   # V8
  - [[3.30, 3.60], [3.30, 4.00]]   # V9
  - [[3.60, 3.40], [4.00, 3.40]]   # V10
  - [[2.80, 2.00], [2.80, 1.60]]   # V11
  - [[1.60, 1.60], [2.80, 2.00]]   # V12
  - [[2.80, 2.00], [2.00, 0.80]]   # V13
  - [[2.00, 0.80], [2.40, 0.80]]   # V14
  - [[0.60, 0.80], [0.00, 0.80]]   # V15
  - [[1.00, 0.60], [1.00, 0.00]]   # V16
  - [[2.40, 0.80], [2.40, 0.00]]   # V17
  - [[3.40, 0.80], [3.40, 0.00]]   # V18
  - [[3.40, 0.80], [4.00, 0.80]]   # V19
  - [[3.60, 3.40], [3.40, 0.80]]   # V20
