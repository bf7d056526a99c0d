# A multi-target survey on the paper's Table I field, on land: six targets
# spread over the field (data/maps/paper-experiment-targets.yaml), visited once
# each in the order the improved colony finds on the leg matrix, then the goal.
# Planned for the 0.28 m hull (radius 0.14 m, raised from the map's 0) with a
# 3 cm margin; every target is reachable with them. The robot stops at each
# target and dwells 2 s (a sample, a photo) before it leaves.
name: paper-multitarget-land
map:
  file: ../data/maps/paper-experiment-targets.yaml
random_seed: 1
simulation_duration: 300.0
planner:
  kind: improved-aco
  order: improved-aco
  safety_margin: 0.03
plant:
  kind: land
sensor:
  kind: ndi
controller:
  kind: los
  los:
    dwell_time: 2.0
