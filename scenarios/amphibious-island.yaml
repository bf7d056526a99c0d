# Amphibious: from the beach across the lagoon to a goal on the island
# (data/maps/amphibious-island.yaml): two shoreline crossings, beach -> water ->
# island. The hybrid plant crawls on land and swims in water, switching at the
# shoreline (witness function); the planner minimises the travel time, crossing
# time included. Sand is slow: the gait's speed
# limit is 0.05 m/s here (an estimate), against 0.10 m/s cruise in water.
# Real hull radius (0.14 m, planning raises the map's radius to it) plus a 3 cm
# margin, and the NDI sensor. An error-controlled integrator isolates each
# shoreline crossing in time.
name: amphibious-island
map:
  file: ../data/maps/amphibious-island.yaml
random_seed: 5
simulation_duration: 150.0
simulator_config:
  integration_scheme: runge_kutta3
  use_error_control: true
  accuracy: 1.0e-4
  max_step_size: 0.016666666666666666
planner:
  kind: improved-aco
  safety_margin: 0.03
plant:
  kind: amphibious
  land:
    max_speed: 0.05
sensor:
  kind: ndi
controller:
  kind: los
