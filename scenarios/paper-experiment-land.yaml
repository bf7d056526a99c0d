# The paper's experiment (Sec. V, Table I field), on land: the robot crawls the
# 200 x 200 cm test field while the NDI tracker follows it. The paper plans for
# a point; we plan for the hull (the default, planner.plan_for_hull: true: the
# map's radius is raised to the hull's 0.14 m), with a 3 cm margin for the
# tracking error, so the 0.28 m sphere keeps clear of the obstacles.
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
