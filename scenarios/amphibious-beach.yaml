# Amphibious: start on the beach, goal in the lagoon beyond the rocks
# (data/maps/amphibious-beach.yaml). The hybrid plant crawls on the sand and swims
# in the water, switching at the shoreline (witness function); the planner
# minimises the travel time, so it leaves the slow sand early: the fastest path
# bends at the shoreline, away from the shortest. Sand is slow: the gait's speed
# limit is 0.05 m/s here (an estimate), against 0.10 m/s cruise in water.
# Real hull radius (0.14 m, planning raises the map's radius to it) plus a 3 cm
# margin, and the NDI sensor. An error-controlled integrator isolates each
# shoreline crossing in time.
name: amphibious-beach
map:
  file: ../data/maps/amphibious-beach.yaml
random_seed: 4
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
