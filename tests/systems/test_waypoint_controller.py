import math

import numpy as np
import pytest
from pydrake.common.value import Value

from systems.allocation import JetParameters, allocation_matrix
from systems.guidance import ControllerParameters
from systems.hydrodynamics import SphereParameters
from systems.waypoint_controller import WaypointController

WP = np.array([[0.0, 0.0], [1.0, 0.0]])


def make(waypoints=WP, pose=(0.0, 0.0, 0.0), valid=1.0):
    controller = WaypointController(ControllerParameters(), SphereParameters(), JetParameters())
    context = controller.CreateDefaultContext()
    controller.get_waypoints_input_port().FixValue(context, Value(np.asarray(waypoints)))
    controller.get_measured_pose_input_port().FixValue(context, list(pose))
    controller.get_measurement_valid_input_port().FixValue(context, [valid])
    return controller, context


def step(controller, context, n=1):
    for _ in range(n):
        update = controller.EvalUniquePeriodicDiscreteUpdate(context)
        context.SetDiscreteState(update)


def test_ports():
    controller, _ = make()
    assert controller.get_measured_pose_input_port().size() == 3
    assert controller.get_measurement_valid_input_port().size() == 1
    assert controller.get_jet_thrusts_output_port().get_name() == "jet_thrusts"
    assert controller.get_jet_thrusts_output_port().size() == 4
    assert controller.get_status_output_port().size() == 2


def test_drives_forward_along_the_path():
    controller, context = make()
    step(controller, context, 2)
    thrusts = controller.get_jet_thrusts_output_port().Eval(context)
    wrench = allocation_matrix(JetParameters()) @ thrusts
    assert wrench[0] > 0.1  # surge forward
    assert thrusts[1] > 0 and thrusts[2] > 0  # the rear jets
    assert abs(wrench[2]) < 1e-9  # on course: no moment
    assert np.all(thrusts >= 0) and np.all(thrusts <= 0.5)


def test_turns_towards_a_waypoint_to_the_left():
    controller, context = make(waypoints=[[0.0, 0.0], [0.0, 1.0]])  # goal straight up, facing +x
    step(controller, context, 2)
    wrench = allocation_matrix(JetParameters()) @ controller.get_jet_thrusts_output_port().Eval(
        context)
    assert wrench[2] > 0  # positive (counter-clockwise) yaw moment


def test_goal_reached_at_rest_stops_the_jets():
    controller, context = make(pose=(1.0, 0.0, 0.0))
    step(controller, context, 3)
    index, reached = controller.get_status_output_port().Eval(context)
    assert reached == 1.0 and index == 1
    assert controller.get_jet_thrusts_output_port().Eval(context) == pytest.approx([0.0] * 4)


def test_idles_without_a_measurement_or_a_path():
    controller, context = make(valid=0.0)
    step(controller, context, 3)
    assert controller.get_jet_thrusts_output_port().Eval(context) == pytest.approx([0.0] * 4)
    controller, context = make(waypoints=np.zeros((0, 2)))
    step(controller, context, 3)
    assert controller.get_jet_thrusts_output_port().Eval(context) == pytest.approx([0.0] * 4)
    assert math.isfinite(float(controller.get_status_output_port().Eval(context)[0]))
