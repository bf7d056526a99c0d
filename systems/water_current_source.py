"""WaterCurrentSource: the WaterCurrent's velocity and acceleration from Drake's C++ primitives."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, Sine

from systems.water_current import CurrentParameters, current_velocity


class WaterCurrentSource(Diagram):
    """The current of :class:`systems.water_current.WaterCurrent`, with no Python at run time.

    Constant: two ``ConstantVectorSource`` s (the velocity, and zero acceleration).
    Sinusoidal, U(t) = U (1 + A sin(2 pi t / T)) along the direction d: a constant
    U d plus a time-based ``Sine`` of amplitude U A d, whose derivative port is the
    acceleration U A (2 pi / T) cos(2 pi t / T) d. The plant evaluates the current on
    every derivative call, so this saves a Python call each time;
    ``tests/systems/test_water_current_source.py`` checks both outputs against the
    pure functions ``current_velocity`` and ``current_acceleration``.

    .. pydrake_system::
        name: WaterCurrentSource
        output_ports:
        - velocity
        - acceleration

    Args:
        parameters: a current of kind ``constant`` or ``sinusoidal``.

    Raises:
        ValueError: for kind ``none`` (no current: add no source).
    """

    def __init__(self, parameters: CurrentParameters):
        super().__init__()
        if parameters.kind not in ("constant", "sinusoidal"):
            raise ValueError(f"current.kind: WaterCurrentSource makes a constant or sinusoidal "
                             f"current, not {parameters.kind!r}")
        builder = DiagramBuilder()
        angle = math.radians(parameters.direction_deg)
        direction = np.array([math.cos(angle), math.sin(angle)])
        if parameters.kind == "constant":
            velocity = builder.AddNamedSystem("velocity", ConstantVectorSource(
                current_velocity(parameters, 0.0)))
            acceleration = builder.AddNamedSystem("acceleration", ConstantVectorSource(
                np.zeros(2)))
            builder.ExportOutput(velocity.get_output_port(0), "velocity")
            builder.ExportOutput(acceleration.get_output_port(0), "acceleration")
        else:
            mean = builder.AddNamedSystem("mean", ConstantVectorSource(
                parameters.speed * direction))
            swing = builder.AddNamedSystem("swing", Sine(
                parameters.speed * parameters.amplitude * direction,
                np.full(2, 2 * math.pi / parameters.period), np.zeros(2)))
            total = builder.AddNamedSystem("velocity", Adder(2, 2))
            builder.Connect(mean.get_output_port(0), total.get_input_port(0))
            builder.Connect(swing.get_output_port(0), total.get_input_port(1))
            builder.ExportOutput(total.get_output_port(), "velocity")
            builder.ExportOutput(swing.get_output_port(1), "acceleration")
        builder.BuildInto(self)

    def get_velocity_output_port(self):
        return self.GetOutputPort("velocity")

    def get_acceleration_output_port(self):
        return self.GetOutputPort("acceleration")
