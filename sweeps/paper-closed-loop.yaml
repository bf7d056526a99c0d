# The paper's comparison in closed loop: traditional ACO, improved ACO and the
# Dijkstra route, each planned and then driven by the water robot with the NDI
# tracker on the paper's textbook map, over 20 seeds (planner and noise seeds).
base: ../scenarios/paper-textbook-water.yaml
seeds: 20
axes:
  planner.kind: [aco, improved-aco, dijkstra]
