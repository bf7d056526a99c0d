# The paper's experiment (Sec. V, Table I field), on land: the robot crawls the
# 200 x 200 cm test field while the NDI tracker follows it. Planned for a point
# robot as in the paper, with a 3 cm planning margin for the tracking error.
name: paper-experiment-land
map:
  file: ../data/maps/paper-experiment-map.yaml
random_seed: 1
simulation_duration: 120.0
planner:
  kind: improved-aco
  safety_margin: 0.03
plant:
  kind: land
sensor:
  kind: ndi
controller:
  kind: los
