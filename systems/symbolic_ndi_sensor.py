"""SymbolicNdiSensor: the NdiSensor without dropouts, built from Drake primitives (C++ only).

The noise model is :class:`systems.ndi_sensor.NdiSensor`'s (and its pure
functions' :func:`~systems.ndi_sensor.noisy_pose` and
:func:`~systems.ndi_sensor.delivered_sample`): the true pose plus scaled
Gaussian noise, sampled periodically and delivered after a fixed latency. Here
no Python runs during a simulation: the sampling is one ``ZeroOrderHold`` of
two samples, the noise and the delivery one ``SymbolicVectorSystem`` evaluated by
Drake in C++.

It covers the common case only, and the ``ndi`` sensor kind builds it there:
no dropouts (``dropout_probability`` 0), no occlusion zones, and a latency
shorter than the sampling period (so the delivered sample is always the newest
or the one before it). Everything else is the Python ``NdiSensor``'s
(:func:`SymbolicNdiSensor.supports` says which). ``tests/systems/test_symbolic_ndi_sensor.py``
checks that both give the same samples to the last bit, open loop and closed loop.
"""

from __future__ import annotations

import math

from pydrake.symbolic import Expression, Variable, if_then_else
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Demultiplexer,
    Multiplexer,
    SymbolicVectorSystem,
    ZeroOrderHold,
)

from systems.ndi_sensor import NdiParameters

_SAMPLE = 5  # a held sample: x, y, psi (noisy) [m, m, rad], valid flag [-], sample time [s]


class SymbolicNdiSensor(Diagram):
    """Sampled, noisy, delayed pose measurement, without dropouts, in Drake primitives.

    Inside: ``held``, a ``ZeroOrderHold`` at the sampling rate of two rows
    (x, y, psi, valid, t_sample): the newest sample and the one before it (both
    start as an empty slot at t = 0 with valid 0), and ``model``: one
    ``SymbolicVectorSystem`` (fed by a ``Multiplexer``, split by a
    ``Demultiplexer``) whose outputs are

    - the delivered measurement: the newer held row with t_sample + latency <=
      t + 1e-9 (the test of :func:`~systems.ndi_sensor.delivered_sample`), else
      the older one;
    - the rows to hold next: the sample to take now (the true pose plus sigma
      times the noise, :func:`~systems.ndi_sensor.noisy_pose`; valid 1; the time
      t), then the newer held row.

    A ``SymbolicVectorSystem`` beside a continuous plant needs continuous state
    (Drake evaluates every subsystem's derivatives), so ``model`` has one state
    that stays 0 (derivative 0: exact for every integrator).

    .. pydrake_system::
        name: SymbolicNdiSensor
        input_ports:
        - state
        - noise (random, Gaussian)
        output_ports:
        - measured_pose
        - measurement_valid

    Without dropouts there is no ``dropout_draw`` input (the Python sensor's
    uniform draws come from a random source added after the noise's, so the same
    seed gives the same noise with either sensor).

    Args:
        parameters: sampling, noise and latency; :func:`supports` must hold.

    Raises:
        ValueError: when the parameters need the Python NdiSensor (dropouts,
            occlusion zones, or a latency of a sampling period or more).
    """

    def __init__(self, parameters: NdiParameters):
        super().__init__()
        reason = self.unsupported(parameters)
        if reason:
            raise ValueError(f"sensor.ndi: SymbolicNdiSensor needs {reason}; "
                             "use NdiSensor")
        p = parameters
        builder = DiagramBuilder()
        inputs = builder.AddNamedSystem("inputs", Multiplexer([6, 3, 2 * _SAMPLE]))
        model = builder.AddNamedSystem("model", _model(p))
        outputs = builder.AddNamedSystem("outputs", Demultiplexer([3, 1, 2 * _SAMPLE]))
        held = builder.AddNamedSystem("held", ZeroOrderHold(p.period, 2 * _SAMPLE))
        builder.Connect(inputs.get_output_port(0), model.get_input_port(0))
        builder.Connect(model.get_output_port(0), outputs.get_input_port(0))
        builder.Connect(outputs.get_output_port(2), held.get_input_port(0))
        builder.Connect(held.get_output_port(0), inputs.get_input_port(2))
        builder.ExportInput(inputs.get_input_port(0), "state")
        builder.ExportInput(inputs.get_input_port(1), "noise")
        builder.ExportOutput(outputs.get_output_port(0), "measured_pose")
        builder.ExportOutput(outputs.get_output_port(1), "measurement_valid")
        builder.BuildInto(self)

    @staticmethod
    def unsupported(parameters: NdiParameters) -> str:
        """Why these parameters need the Python NdiSensor ('' when this one covers them)."""
        if parameters.dropout_probability > 0:
            return "dropout_probability 0"
        if parameters.occlusion_zones:
            return "no occlusion_zones"
        if not parameters.latency < parameters.period:
            return "a latency shorter than the sampling period"
        return ""

    @classmethod
    def supports(cls, parameters: NdiParameters) -> bool:
        """True when this sensor models ``parameters`` exactly as NdiSensor does."""
        return not cls.unsupported(parameters)

    def get_state_input_port(self):
        return self.GetInputPort("state")

    def get_noise_input_port(self):
        return self.GetInputPort("noise")

    def get_measured_pose_output_port(self):
        return self.GetOutputPort("measured_pose")

    def get_measurement_valid_output_port(self):
        return self.GetOutputPort("measurement_valid")


def _model(p: NdiParameters) -> SymbolicVectorSystem:
    """Inputs: state (6), noise (3), the newer and the older held row (5 each). Outputs: the
    delivered (x, y, psi) and valid flag, then the rows to hold next: (x, y, psi, 1, t) of
    the sample taken now, and the newer held row."""
    t = Variable("t")
    state = [Variable(f"state_{i}") for i in range(6)]
    noise = [Variable(f"noise_{i}") for i in range(3)]
    newer = [Variable(f"newer_{i}") for i in range(_SAMPLE)]
    older = [Variable(f"older_{i}") for i in range(_SAMPLE)]
    dummy = Variable("unused_state")
    sigma_xy, sigma_psi = p.position_rms / math.sqrt(2.0), math.radians(p.heading_rms_deg)
    delivered = newer[4] + p.latency <= t + 1e-9
    return SymbolicVectorSystem(
        time=t, state=[dummy], input=state + noise + newer + older, dynamics=[0.0 * dummy],
        output=[*(if_then_else(delivered, newer[i], older[i]) for i in range(4)),
                state[0] + sigma_xy * noise[0], state[1] + sigma_xy * noise[1],
                state[2] + sigma_psi * noise[2], Expression(1.0), t, *newer])
