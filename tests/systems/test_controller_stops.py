"""The controller stops the simulator at the goal from its own event (no per-step monitor)."""

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource

from systems.allocation import JetParameters
from systems.guidance import ControllerParameters
from systems.hydrodynamics import SphereParameters
from systems.waypoint_controller import WaypointController


def test_reaching_the_goal_ends_advance_to_at_that_tick():
    # At rest on the goal of a 1 m path: the first tick (t = 0) initialises the estimate
    # from the measurement, finds the goal reached (within 3 cm, slower than 2 cm/s) and
    # stops the run there, instead of running to 5 s.
    builder = DiagramBuilder()
    controller = builder.AddSystem(WaypointController(ControllerParameters(), SphereParameters(),
                                                      JetParameters()))
    path = builder.AddSystem(ConstantValueSource(Value(np.array([[0.0, 0.0], [1.0, 0.0]]))))
    pose = builder.AddSystem(ConstantVectorSource([1.0, 0.0, 0.0]))
    valid = builder.AddSystem(ConstantVectorSource([1.0]))
    builder.Connect(path.get_output_port(0), controller.get_waypoints_input_port())
    builder.Connect(pose.get_output_port(0), controller.get_measured_pose_input_port())
    builder.Connect(valid.get_output_port(0), controller.get_measurement_valid_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    status = simulator.AdvanceTo(5.0)
    assert status.reason() == status.ReturnReason.kReachedTerminationCondition
    assert simulator.get_context().get_time() == 0.0
    context = controller.GetMyContextFromRoot(simulator.get_context())
    assert controller.get_status_output_port().Eval(context)[1] == 1.0
    assert WaypointController.STOPS_AT_GOAL
