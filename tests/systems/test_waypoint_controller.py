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


# --- Lost tracking (issue 8): dead-reckon at most max_dead_reckoning, then hold. ---

def test_holds_after_the_dead_reckoning_limit_and_resumes():
    controller, context = make()
    period = ControllerParameters().period  # 0.02 s; max_dead_reckoning 1 s = 50 ticks
    step(controller, context, 5)
    assert np.max(controller.get_jet_thrusts_output_port().Eval(context)) > 0  # driving
    controller.get_measurement_valid_input_port().FixValue(context, [0.0])
    step(controller, context, 49)  # 0.98 s without a sample: still dead-reckoning
    assert np.max(controller.get_jet_thrusts_output_port().Eval(context)) > 0
    step(controller, context, 2)  # 1.02 s: hold
    assert controller.get_jet_thrusts_output_port().Eval(context) == pytest.approx([0.0] * 4)
    step(controller, context, int(5.0 / period))
    assert controller.get_jet_thrusts_output_port().Eval(context) == pytest.approx([0.0] * 4)
    controller.get_measurement_valid_input_port().FixValue(context, [1.0])
    step(controller, context, 2)  # valid samples again: it drives on
    assert np.max(controller.get_jet_thrusts_output_port().Eval(context)) > 0
    assert controller.get_status_output_port().Eval(context)[1] == 0.0


def test_waypoints_are_a_cache_entry_of_the_context():
    # Two contexts of one controller, each with its own path, do not share a cache.
    controller, a = make(waypoints=[[0.0, 0.0], [1.0, 0.0]])
    b = controller.CreateDefaultContext()
    controller.get_waypoints_input_port().FixValue(b, Value(np.array([[0.0, 0.0], [0.0, 1.0]])))
    controller.get_measured_pose_input_port().FixValue(b, [0.0, 0.0, 0.0])
    controller.get_measurement_valid_input_port().FixValue(b, [1.0])
    step(controller, a, 2)
    step(controller, b, 2)
    B = allocation_matrix(JetParameters())
    wrench_a = B @ controller.get_jet_thrusts_output_port().Eval(a)
    wrench_b = B @ controller.get_jet_thrusts_output_port().Eval(b)
    assert abs(wrench_a[2]) < 1e-9 and wrench_b[2] > 0
    assert not any(isinstance(v, list) for v in vars(controller).values())


def test_speed_limit_caps_the_cruise_speed():
    # On land the gait limit (0.08 m/s) is below the cruise speed (0.10 m/s): on a long
    # straight the controller asks for 0.08 m/s, i.e. X = drag(0.08) + K_V (0.08 - u_hat)
    # (K_V = 2 N s/m here, so the jets do not saturate).
    from systems.hydrodynamics import surge_drag

    far = [[0.0, 0.0], [100.0, 0.0]]
    controller = WaypointController(ControllerParameters(velocity_kp=2.0), SphereParameters(),
                                    JetParameters(), speed_limit=0.08)
    context = controller.CreateDefaultContext()
    controller.get_waypoints_input_port().FixValue(context, Value(np.asarray(far)))
    controller.get_measured_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    controller.get_measurement_valid_input_port().FixValue(context, [1.0])
    step(controller, context, 2)  # at rest: u_hat = 0
    wrench = allocation_matrix(JetParameters()) @ controller.get_jet_thrusts_output_port().Eval(
        context)
    assert wrench[0] == pytest.approx(surge_drag(SphereParameters(), 0.08) + 2.0 * 0.08)
    with pytest.raises(ValueError, match="speed_limit"):
        WaypointController(ControllerParameters(), SphereParameters(), JetParameters(), 0.0)
