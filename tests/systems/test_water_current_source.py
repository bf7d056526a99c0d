"""The C++ current source against the pure current functions (and the Python WaterCurrent)."""

import numpy as np
import pytest

from systems.water_current import (
    CurrentParameters,
    WaterCurrent,
    current_acceleration,
    current_velocity,
)
from systems.water_current_source import WaterCurrentSource


@pytest.mark.parametrize("parameters", [
    CurrentParameters(kind="constant", speed=0.03, direction_deg=120.0),
    CurrentParameters(kind="sinusoidal", speed=0.02, direction_deg=-30.0, amplitude=0.5,
                      period=20.0),
])
def test_outputs_follow_the_pure_functions(parameters):
    source, python = WaterCurrentSource(parameters), WaterCurrent(parameters)
    context, python_context = source.CreateDefaultContext(), python.CreateDefaultContext()
    for t in np.linspace(0.0, 45.0, 37):
        context.SetTime(t)
        python_context.SetTime(t)
        velocity = source.get_velocity_output_port().Eval(context)
        acceleration = source.get_acceleration_output_port().Eval(context)
        assert velocity == pytest.approx(current_velocity(parameters, t), abs=1e-15)
        assert acceleration == pytest.approx(current_acceleration(parameters, t), abs=1e-15)
        assert velocity == pytest.approx(python.get_velocity_output_port().Eval(python_context),
                                         abs=1e-15)


def test_sinusoidal_by_hand():
    # 2 cm/s to +y swinging by 50 % over 20 s: at t = 5 s (a quarter period) the speed is
    # 3 cm/s and the acceleration 0; at t = 0 it is 2 cm/s, accelerating at
    # 0.02 * 0.5 * 2 pi / 20 = 3.14 mm/s^2.
    p = CurrentParameters(kind="sinusoidal", speed=0.02, direction_deg=90.0, amplitude=0.5,
                          period=20.0)
    source = WaterCurrentSource(p)
    context = source.CreateDefaultContext()
    context.SetTime(5.0)
    assert source.get_velocity_output_port().Eval(context) == pytest.approx([0.0, 0.03])
    assert source.get_acceleration_output_port().Eval(context) == pytest.approx([0.0, 0.0],
                                                                                 abs=1e-12)
    context.SetTime(0.0)
    assert source.get_acceleration_output_port().Eval(context) == pytest.approx(
        [0.0, 0.02 * 0.5 * 2 * np.pi / 20], rel=1e-12, abs=1e-15)


def test_no_current_is_refused():
    with pytest.raises(ValueError, match="current.kind"):
        WaterCurrentSource(CurrentParameters(kind="none"))
