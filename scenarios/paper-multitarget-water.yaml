# A multi-target survey on the paper's Table I field, in water: six targets
# spread over the field, visited once each in the order the improved colony
# finds on the leg matrix, then the goal. The targets replace those of the map
# file (used by paper-multitarget-land): in water the sphere swings 6-8 cm wide
# in sharp turns, and the land scenario's bottom targets lead through the gap
# between obstacles C and D, where the hull has 6 cm of free band; there its
# hull touched obstacle C. These keep clear of that gap. Planned for the 0.28 m
# hull (radius 0.14 m, raised from the map's 0) with a 4 cm margin (hull
# clearance 22 mm; 5 mm with 3 cm); every target is reachable with them. The
# robot stops at each target and dwells 2 s before it leaves.
name: paper-multitarget-water
map:
  file: ../data/maps/paper-experiment-targets.yaml
  targets: [[0.25, 1.00], [1.80, 1.80], [0.25, 0.25], [1.05, 0.95], [1.00, 1.80], [1.30, 0.80]]
random_seed: 1
simulation_duration: 300.0
planner:
  kind: improved-aco
  order: improved-aco
  safety_margin: 0.04
plant:
  kind: water
sensor:
  kind: ndi
controller:
  kind: los
  los:
    dwell_time: 2.0
