# The paper's simulation map (Figs. 2-4) with its MAKLINK links, in water:
# improved ACO plan, LOS controller, hydrodynamic sphere, NDI tracker.
# The paper plans for a point robot (map robot_radius 0); a 3 cm planning margin
# gives the tracking error room (given links are then replaced by our own).
name: paper-textbook-water
map:
  file: ../data/maps/textbook-map.yaml
random_seed: 1
simulation_duration: 90.0
planner:
  kind: improved-aco
  safety_margin: 0.03
plant:
  kind: water
sensor:
  kind: ndi
controller:
  kind: los
