"""Issue 13 (simulation speed), independent tester: the fast systems on hostile inputs.

- SymbolicNdiSensor against the Python NdiSensor (unchanged since before the speed work)
  to the last bit, open loop, under odd rates, latencies at the limits, reads at and
  between sample times, and a start time that is not 0;
- the allocator's whole-request shortcut against its LP step (bit for bit) and the
  two-LP reference, on denormal, huge, zero and exactly fitting wrenches and other jet
  geometries;
- the controller's per-plan route cache on routes with very short segments.
"""

import itertools
import math

import numpy as np
import pytest
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LinearSystem,
    LogVectorOutput,
    RandomSource,
)

from systems.allocation import JetAllocator, JetParameters, allocation_matrix
from systems.guidance import ControllerParameters, corner_cosine, corner_speed
from systems.hydrodynamics import SphereParameters
from systems.ndi_sensor import NdiParameters, NdiSensor
from systems.symbolic_ndi_sensor import SymbolicNdiSensor
from systems.waypoint_controller import WaypointController

# -- the sensor -----------------------------------------------------------------------------


def _sensor_log(sensor, p: NdiParameters, read_period: float, duration: float,
                t0: float = 0.0):
    """(times, poses, valids) read every read_period from a sensor on a continuous plant
    (x' = A x, so the integrator steps between the events) with Gaussian noise drawn at
    the sensor's period, seeded."""
    builder = DiagramBuilder()
    builder.AddSystem(sensor)
    a = np.zeros((6, 6))
    a[0, 1], a[1, 0], a[2, 3], a[3, 2], a[4, 4], a[5, 5] = 1.0, -1.0, 0.7, -0.7, -0.3, 0.1
    plant = builder.AddSystem(LinearSystem(a, np.zeros((6, 1)), np.eye(6), np.zeros((6, 1))))
    zero = builder.AddSystem(ConstantVectorSource([0.0]))
    builder.Connect(zero.get_output_port(0), plant.get_input_port(0))
    builder.Connect(plant.get_output_port(0), sensor.GetInputPort("state"))
    noise = builder.AddSystem(RandomSource(RandomDistribution.kGaussian, 3, p.period))
    builder.Connect(noise.get_output_port(0), sensor.GetInputPort("noise"))
    if sensor.HasInputPort("dropout_draw"):  # the Python sensor's, after the noise
        drop = builder.AddSystem(RandomSource(RandomDistribution.kUniform, 1, p.period))
        builder.Connect(drop.get_output_port(0), sensor.GetInputPort("dropout_draw"))
    pose = LogVectorOutput(sensor.GetOutputPort("measured_pose"), builder, read_period)
    valid = LogVectorOutput(sensor.GetOutputPort("measurement_valid"), builder, read_period)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    x0 = [1.0, 0.0, 0.5, 0.0, 1.0, 1e-3]
    context.SetContinuousState(np.concatenate([x0, np.zeros(
        context.num_continuous_states() - 6)]))  # (the symbolic sensor's dummy state: 0)
    context.SetTime(t0)
    diagram.SetRandomContext(context, RandomGenerator(11))
    simulator.AdvanceTo(t0 + duration)
    return (pose.FindLog(context).sample_times(), pose.FindLog(context).data(),
            valid.FindLog(context).data())


_P60 = 1.0 / 60.0


@pytest.mark.parametrize("rate, latency, read_period, t0", [
    (60.0, 0.0, _P60, 0.0),  # reads exactly at every sample time, no latency
    (60.0, 1e-9, _P60 / 4, 0.0),  # latency inside the 1e-9 delivery slack
    (60.0, 1.5e-9, _P60 / 3, 0.0),  # just past the slack
    (60.0, math.nextafter(_P60, 0.0), 0.007, 0.0),  # the largest latency it accepts
    (60.0, _P60 - 1e-9, 2 * _P60, 0.0),  # a delivery 1e-9 s before the next sample
    (7.0, 0.1, 0.02, 0.3),  # slow tracker, reads not a multiple of its period, late start
    (120.0, 0.008, 1 / 50, 0.0),
    (33.333, 0.015, 1 / 240, 0.0),  # a period that is no round number
    (1000.0, 0.0005, 0.0003, 0.0),  # reads faster than the samples
])
def test_symbolic_sensor_gives_the_python_sensors_reads_to_the_last_bit(rate, latency,
                                                                        read_period, t0):
    p = NdiParameters(rate=rate, latency=latency, position_rms=1e-3, heading_rms_deg=0.5)
    assert SymbolicNdiSensor.supports(p)
    duration = min(1.5, 30 * p.period)
    a = _sensor_log(NdiSensor(p), p, read_period, duration, t0)
    b = _sensor_log(SymbolicNdiSensor(p), p, read_period, duration, t0)
    assert a[0].shape == b[0].shape and np.array_equal(a[0], b[0])
    assert np.array_equal(a[1], b[1]), "measured_pose differs"
    assert np.array_equal(a[2], b[2]), "measurement_valid differs"
    assert a[2][0, -1] == 1.0 and np.any(a[2][0] == 0.0)  # delivery and the empty start


@pytest.mark.parametrize("rate", [60.0, 50.0, 7.0, 3.0, 0.7])
def test_a_latency_of_one_period_or_more_is_refused_and_the_ndi_kind_falls_back(rate):
    from diagrams.registry import _ndi_sensor

    period = 1.0 / rate
    for latency in (period, math.nextafter(period, math.inf), 1.5 * period, 3 * period):
        p = NdiParameters(rate=rate, latency=latency)
        assert not SymbolicNdiSensor.supports(p)
        with pytest.raises(ValueError, match="sensor.ndi: SymbolicNdiSensor needs a latency "
                                             "shorter than the sampling period"):
            SymbolicNdiSensor(p)

        class Section:
            ndi = p

        class Build:
            def feed_random(self, *args):
                pass

        assert isinstance(_ndi_sensor(Section, Build()), NdiSensor)
    p = NdiParameters(rate=rate, latency=math.nextafter(period, 0.0))
    assert SymbolicNdiSensor.supports(p)


# -- the allocator --------------------------------------------------------------------------

_GEOMETRIES = [
    JetParameters(),
    JetParameters(toe_angle_deg=5.0, max_thrust=1.7),
    JetParameters(toe_angle_deg=85.0),
    JetParameters(position_angles_deg=[10.0, 100.0, 200.0, 300.0], toe_angle_deg=40.0,
                  radius=0.3, max_thrust=3.0),
    JetParameters(radius=50.0, max_thrust=1e-3),
    # jet 3 almost on jet 1, pushing the other way: two null components of 3e-11, above
    # the 1e-12 threshold of the shortcut (every jet moves mu). No positive pure yaw at
    # all; at the negative yaw limit the two-step LP is ill-posed (an s a few ulps from 1
    # flips lambda between 0 and 1), so there allocate() and allocate_by_lp() may differ,
    # as they did before issue 13 (both bit for bit as at d53f409 on 20k wrenches).
    JetParameters(position_angles_deg=[45.0, 135.0, 45.00000001, 315.0], toe_angle_deg=20.0),
]
_ILL_POSED = {len(_GEOMETRIES) - 1}


@pytest.mark.parametrize("k", range(len(_GEOMETRIES)))
def test_allocator_shortcut_is_the_lp_step_bit_for_bit_on_hostile_wrenches(k):
    jets = _GEOMETRIES[k]
    allocator = JetAllocator(allocation_matrix(jets))
    rng = np.random.default_rng(13 + k)
    wrenches = []
    # Exactly fitting requests on the boundary of what the jets can give (each jet idle,
    # half or full), a rounding step in and out.
    for combo in itertools.product([0.0, 0.5, 1.0], repeat=4):
        w = allocator.B @ (np.array(combo) * jets.max_thrust)
        for scale in (1.0, 1.0 - 2**-53, 1.0 + 2**-52, 1.0 - 1e-12, 1.0 + 1e-12):
            wrenches.append(w * scale)
    scales = [5e-324, 1e-310, 1e-300, 1e-12, 1e-3, 0.1, 1.0, 10.0, 1e6, 1e300]
    for j in range(600):
        w = rng.normal(size=3) * rng.choice(scales)
        if j % 3 == 0:
            w[rng.integers(3)] = 0.0
        if j % 5 == 0:
            w[rng.integers(3)] = -0.0
        wrenches.append(w)
    wrenches += [np.zeros(3), -np.zeros(3), np.array([5e-324, -5e-324, 5e-324])]
    fitted = 0
    for w in wrenches:
        for t_max in (jets.max_thrust, 0.5, 7.0):
            fast = allocator.allocate(w, t_max)
            loop = np.array(allocator._allocate(w, t_max, shortcut=False))
            assert np.array_equal(fast, loop), (w.tolist(), t_max)
            reference = allocator.allocate_by_lp(w, t_max)
            assert k in _ILL_POSED or np.max(np.abs(fast - reference)) <= 1e-12 * t_max, (w.tolist(), t_max)
            assert np.all(fast >= 0.0) and np.all(fast <= t_max)
            fitted += bool(np.allclose(allocator.B @ fast, w, rtol=0, atol=1e-12 * t_max))
    assert fitted > 100  # the shortcut's case was exercised


# -- the controller's route cache -----------------------------------------------------------


def test_corner_cosine_of_two_segments_too_short_for_their_product_does_not_divide_by_zero():
    # Both segments are > 0 long, but the product of their lengths underflows to 0.
    route = [(0.0, 0.0), (1e-300, 0.0), (2e-300, 1e-300), (1.0, 1.0)]
    cosine = corner_cosine(route, 1)
    assert cosine is None or -1.0 <= cosine <= 1.0
    p = ControllerParameters()
    assert 0.0 < corner_speed(p, route, 1) <= p.cruise_speed


def test_the_controller_runs_a_route_with_near_duplicate_waypoints():
    # Before the route cache the corner cosine was only computed at the active corner, and
    # the robot passes these tiny segments at once; precomputed for every corner it
    # raised ZeroDivisionError when the plan arrived.
    route = np.array([[0.0, 0.0], [1e-300, 0.0], [2e-300, 1e-300], [1.0, 1.0]])
    controller = WaypointController(ControllerParameters(), SphereParameters(),
                                    JetParameters())
    context = controller.CreateDefaultContext()
    controller.get_waypoints_input_port().FixValue(context, route)
    controller.get_measured_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    controller.get_measurement_valid_input_port().FixValue(context, [1.0])
    controller.get_mode_input_port().FixValue(context, [1.0])
    context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    assert controller.get_status_output_port().Eval(context)[0] == 3  # the tiny ones passed
    assert np.max(controller.get_jet_thrusts_output_port().Eval(context)) > 0
