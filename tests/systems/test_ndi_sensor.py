"""The NDI sensor: ports, noise statistics, latency, dropouts, occlusion and seeding."""

import math

import numpy as np
import pytest
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    AddRandomInputs,
    ConstantVectorSource,
    LogVectorOutput,
    RandomSource,
    Sine,
)
from shapely.geometry import Polygon

from systems.ideal_sensor import IdealSensor
from systems.ndi_sensor import (
    NdiParameters,
    NdiSensor,
    delivered_sample,
    noisy_pose,
    sample_valid,
)

TRUE_STATE = [0.5, 1.2, 0.3, 0.0, 0.0, 0.0]


def sensor_run(parameters, duration, seed=0, state=TRUE_STATE):
    builder = DiagramBuilder()
    sensor = builder.AddSystem(NdiSensor(parameters))
    source = builder.AddSystem(ConstantVectorSource(state))
    noise = builder.AddSystem(RandomSource(RandomDistribution.kGaussian, 3, parameters.period))
    drop = builder.AddSystem(RandomSource(RandomDistribution.kUniform, 1, parameters.period))
    builder.Connect(source.get_output_port(0), sensor.get_state_input_port())
    builder.Connect(noise.get_output_port(0), sensor.get_noise_input_port())
    builder.Connect(drop.get_output_port(0), sensor.get_dropout_input_port())
    pose_log = LogVectorOutput(sensor.get_measured_pose_output_port(), builder, parameters.period)
    valid_log = LogVectorOutput(sensor.get_measurement_valid_output_port(), builder,
                                parameters.period)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.SetRandomContext(context, RandomGenerator(seed))
    simulator.AdvanceTo(duration)
    return (pose_log.FindLog(context).data().T, valid_log.FindLog(context).data().ravel(),
            pose_log.FindLog(context).sample_times())


def test_ports():
    sensor = NdiSensor(NdiParameters())
    assert sensor.get_state_input_port().size() == 6
    assert sensor.get_noise_input_port().size() == 3
    assert sensor.get_dropout_input_port().size() == 1
    # Both draws are random ports: AddRandomInputs finds and feeds exactly two.
    builder = DiagramBuilder()
    builder.AddSystem(NdiSensor(NdiParameters()))
    assert AddRandomInputs(0.1, builder) == 2
    assert sensor.get_measured_pose_output_port().get_name() == "measured_pose"
    assert sensor.get_measured_pose_output_port().size() == 3
    assert sensor.get_measurement_valid_output_port().size() == 1
    ideal = IdealSensor()
    assert ideal.get_measured_pose_output_port().size() == 3


def test_noise_statistics_match_the_configured_rms():
    p = NdiParameters(position_rms=0.15e-3, heading_rms_deg=0.2)
    pose, valid, _ = sensor_run(p, 100.0)  # 6000 samples
    pose, valid = pose[10:], valid[10:]
    assert np.all(valid == 1.0)
    err = pose - np.array(TRUE_STATE[:3])
    radial_rms = math.sqrt(np.mean(err[:, 0] ** 2 + err[:, 1] ** 2))
    # 6000 samples: the RMS estimate is within ~1 % (chi-square, 12000 dof); allow 4 %.
    assert radial_rms == pytest.approx(0.15e-3, rel=0.04)
    assert np.std(err[:, 2]) == pytest.approx(math.radians(0.2), rel=0.04)
    assert abs(np.mean(err[:, 0])) < 4 * 0.15e-3 / math.sqrt(2) / math.sqrt(len(err))


def test_latency_delays_delivery():
    p = NdiParameters(position_rms=0.0, heading_rms_deg=0.0, latency=0.015)
    buffer = np.array([[0.0, 1.0, 1.0, 0.0, 1.0], [1 / 60, 2.0, 2.0, 0.0, 1.0]])
    assert delivered_sample(buffer, 0.010, p.latency) is None  # nothing old enough
    assert delivered_sample(buffer, 0.016, p.latency)[1] == 1.0  # t=0 sample, 15 ms later
    assert delivered_sample(buffer, 1 / 60 + 0.015, p.latency)[1] == 2.0


def test_dropout_probability():
    p = NdiParameters(dropout_probability=0.3)
    _, valid, _ = sensor_run(p, 50.0)  # 3000 samples
    lost = 1.0 - np.mean(valid[5:])
    # Binomial: sd = sqrt(0.3 * 0.7 / 3000) = 0.0084; allow 4 sd.
    assert lost == pytest.approx(0.3, abs=0.034)


def test_occlusion_zone_hides_the_robot():
    zone = [[0.4, 1.1], [0.6, 1.1], [0.6, 1.3], [0.4, 1.3]]
    _, valid, _ = sensor_run(NdiParameters(occlusion_zones=[zone]), 1.0)
    assert np.all(valid == 0.0)
    _, valid, _ = sensor_run(NdiParameters(occlusion_zones=[zone]), 1.0,
                             state=[1.5, 1.5, 0, 0, 0, 0])
    assert np.all(valid[3:] == 1.0)


def test_same_seed_same_noise_other_seed_other_noise():
    p = NdiParameters()
    a, _, _ = sensor_run(p, 1.0, seed=4)
    b, _, _ = sensor_run(p, 1.0, seed=4)
    c, _, _ = sensor_run(p, 1.0, seed=5)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("field, value", [("rate", 0.0), ("position_rms", -1.0),
                                          ("dropout_probability", 1.5), ("latency", -0.1)])
def test_bad_parameters(field, value):
    with pytest.raises(ValueError, match=f"sensor.ndi.{field}"):
        NdiParameters(**{field: value})


def test_the_sensor_system_follows_its_pure_functions():
    # Time-varying true pose, noise and dropout draws (Sine sources, known in closed form),
    # with dropouts by probability and an occlusion zone: every logged measurement equals
    # the pure model (noisy_pose, sample_valid, delivered_sample over all samples so far).
    p = NdiParameters(dropout_probability=0.3, position_rms=1e-3,
                      occlusion_zones=[[[0.05, -1.0], [0.15, -1.0], [0.15, 1.0], [0.05, 1.0]]])
    amplitude = {"state": [0.2, 0.1, 1.0, 0, 0, 0], "noise": [1.0, -0.7, 0.5], "drop": [0.5]}
    frequency = {"state": [0.9, 1.3, 0.4, 1, 1, 1], "noise": [37.0, 23.0, 11.0], "drop": [29.0]}

    def signal(name, t):
        return np.asarray(amplitude[name]) * np.sin(np.asarray(frequency[name]) * t) + (
            0.5 if name == "drop" else 0.0)

    builder = DiagramBuilder()
    sensor = builder.AddSystem(NdiSensor(p))
    for name, port in (("state", sensor.get_state_input_port()),
                       ("noise", sensor.get_noise_input_port())):
        size = len(amplitude[name])
        source = builder.AddSystem(Sine(np.array(amplitude[name], dtype=float),
                                        np.array(frequency[name], dtype=float), np.zeros(size)))
        builder.Connect(source.get_output_port(0), port)
    wave = builder.AddSystem(Sine(np.array([0.5]), np.array([29.0]), np.zeros(1)))
    half = builder.AddSystem(ConstantVectorSource([0.5]))
    add = builder.AddSystem(Adder(2, 1))
    builder.Connect(wave.get_output_port(0), add.get_input_port(0))
    builder.Connect(half.get_output_port(0), add.get_input_port(1))
    builder.Connect(add.get_output_port(), sensor.get_dropout_input_port())
    pose_log = LogVectorOutput(sensor.get_measured_pose_output_port(), builder, 0.02)
    valid_log = LogVectorOutput(sensor.get_measurement_valid_output_port(), builder, 0.02)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(3.0)
    context = simulator.get_context()
    times = pose_log.FindLog(context).sample_times()
    poses, valids = pose_log.FindLog(context).data().T, valid_log.FindLog(context).data()[0]

    zones = [Polygon(z) for z in p.occlusion_zones]
    rows, last = [], np.zeros(3)
    checked_invalid = 0
    for t, pose, valid in zip(times, poses, valids):
        while len(rows) * p.period < t - 1e-12:  # the samples taken before this read
            ts = len(rows) * p.period
            state = signal("state", ts)
            rows.append([ts, *noisy_pose(p, state, signal("noise", ts)),
                         1.0 if sample_valid(p, zones, state, float(signal("drop", ts)[0]))
                         else 0.0])
        buffer = np.array(rows) if rows else np.zeros((0, 5))
        newest = delivered_sample(buffer, t, p.latency)
        newest_valid = delivered_sample(buffer, t, p.latency, valid_only=True)
        expected_pose = newest_valid[1:4] if newest_valid is not None else last
        assert pose == pytest.approx(expected_pose, abs=1e-15), t
        assert valid == (1.0 if newest is not None and newest[4] > 0.5 else 0.0), t
        checked_invalid += valid == 0.0
    assert 10 < checked_invalid < len(times) - 10  # both cases were exercised
