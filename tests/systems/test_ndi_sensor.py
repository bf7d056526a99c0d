"""The NDI sensor: ports, noise statistics, latency, dropouts, occlusion and seeding."""

import math

import numpy as np
import pytest
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    AddRandomInputs,
    ConstantVectorSource,
    LogVectorOutput,
    RandomSource,
)

from systems.ideal_sensor import IdealSensor
from systems.ndi_sensor import NdiParameters, NdiSensor, delivered_sample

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
