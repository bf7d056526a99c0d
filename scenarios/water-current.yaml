# The textbook map in water with a 2 cm/s current flowing towards -y (about a
# fifth of the cruise speed), its speed swinging by +-50 % over 20 s.
name: water-current
map:
  file: ../data/maps/textbook-map.yaml
random_seed: 3
simulation_duration: 120.0
planner:
  kind: improved-aco
  safety_margin: 0.03
plant:
  kind: water
sensor:
  kind: ndi
controller:
  kind: los
current:
  kind: sinusoidal
  speed: 0.02
  direction_deg: -90.0
  amplitude: 0.5
  period: 20.0
