# The order solvers compared in closed loop: the land survey on the Table I field
# (six targets, 2 s dwell) with each way of ordering the targets, over 5 seeds
# (planner and noise seeds). The mission's time follows the order's length.
base: ../scenarios/paper-multitarget-land.yaml
seeds: 5
axes:
  planner.order: [given, nearest, aco, improved-aco, exact]
