# The paper's experiment field on land with the robot's real footprint: a disc
# of radius 0.14 m (the 0.28 m sphere), given explicitly as the map's robot_radius.
# The map is inflated by it for planning (plus a 3 cm margin). Since closed-loop
# planning raises the radius to the hull's by default, this now plans as
# paper-experiment-land does, with another seed-independent duration (150 s).
name: paper-experiment-land-radius
map:
  file: ../data/maps/paper-experiment-map.yaml
  robot_radius: 0.14
random_seed: 1
simulation_duration: 150.0
planner:
  kind: improved-aco
  safety_margin: 0.03
plant:
  kind: land
sensor:
  kind: ndi
controller:
  kind: los
