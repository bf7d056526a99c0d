# The paper's simulation map (Figs. 2-4), in water: improved ACO plan, LOS
# controller, hydrodynamic sphere, NDI tracker. The original 2 x 2 m map admits
# a disc of radius 0.09 m at most, so the real 0.28 m sphere cannot drive it:
# this closed-loop run uses the map scaled x2 (a 4 x 4 m pool, textbook-map-x2.yaml).
# The planning reproduction (reproduce_paper.py) keeps the original map.
# Planned for the hull (radius 0.14 m) plus a 3 cm margin for the tracking error.
name: paper-textbook-water
map:
  file: ../data/maps/textbook-map-x2.yaml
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
