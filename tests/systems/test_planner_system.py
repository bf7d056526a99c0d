import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator

from planning.errors import PlanningError
from planning.planners import plan
from systems.planner_system import PlannerSystem, seed_from_uniform


def test_plans_at_initialisation(textbook_map):
    system = PlannerSystem(textbook_map, "dijkstra")
    assert system.get_waypoints_output_port().get_name() == "waypoints"
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    assert system.get_waypoints_output_port().Eval(context).shape == (0, 2)  # before
    simulator.Initialize()
    waypoints = system.get_waypoints_output_port().Eval(context)
    assert waypoints == pytest.approx(plan(textbook_map, "dijkstra").path)
    assert waypoints.shape == (8, 2)


def test_seed_follows_the_seed_port(textbook_map):
    system = PlannerSystem(textbook_map, "improved-aco", {"iterations": 5}, default_seed=7)
    context = system.CreateDefaultContext()
    assert system.seed(context) == 7
    system.get_seed_input_port().FixValue(context, [0.25])
    assert system.seed(context) == 2**29
    assert seed_from_uniform(0.0) == 0 and seed_from_uniform(1.0) < 2**31
    simulator = Simulator(system, context)
    simulator.get_mutable_context().SetTime(0.0)
    system.SetRandomContext(context, RandomGenerator(0))
    simulator.Initialize()
    result = system.get_plan(context)
    expected = plan(textbook_map, "improved-aco", seed=2**29, aco_options={"iterations": 5})
    assert np.array_equal(result.path, expected.path)


def test_unknown_planner_is_refused(textbook_map):
    with pytest.raises(PlanningError, match="planner.kind"):
        PlannerSystem(textbook_map, "teleport")


def test_a_mission_outputs_its_waypoints_and_target_flags(experiment_map):
    targets = [[0.2, 0.2], [1.8, 1.8], [1.0, 0.2]]
    spec = experiment_map.with_changes(targets=targets)
    system = PlannerSystem(spec, "visibility", order="exact")
    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    assert system.get_target_flags_output_port().Eval(context).shape == (0,)  # before
    simulator.Initialize()
    waypoints = system.get_waypoints_output_port().Eval(context)
    flags = system.get_target_flags_output_port().Eval(context)
    assert flags.shape == (len(waypoints),) and flags.sum() == 3
    plan_ = system.get_plan(context)
    assert [list(p) for p in waypoints[flags]] == [targets[k] for k in plan_.order]
    assert not flags[0] and not flags[-1]  # start and goal are not targets
    expected = plan(spec, "visibility", order="exact")
    assert np.array_equal(waypoints, expected.path)


def test_one_goal_flags_are_all_false_and_bad_orders_are_refused(textbook_map, experiment_map):
    system = PlannerSystem(textbook_map, "dijkstra")
    simulator = Simulator(system)
    simulator.Initialize()
    flags = system.get_target_flags_output_port().Eval(simulator.get_context())
    assert flags.shape == (8,) and not flags.any()
    with pytest.raises(PlanningError, match="planner.order"):
        PlannerSystem(textbook_map, "dijkstra", order="random")
    many = experiment_map.with_changes(targets=[[0.1 + 0.12 * k, 0.1] for k in range(13)])
    with pytest.raises(PlanningError, match="at most 12"):
        PlannerSystem(many, "dijkstra", order="exact")
