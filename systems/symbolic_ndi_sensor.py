"""SymbolicNdiSensor: the NdiSensor without dropouts, built from Drake primitives (C++ only).

The noise model is :class:`systems.ndi_sensor.NdiSensor`'s (and its pure
functions' :func:`~systems.ndi_sensor.noisy_pose` and
:func:`~systems.ndi_sensor.delivered_sample`): the true pose plus scaled
Gaussian noise, sampled periodically and delivered after a fixed latency. Here
no Python runs during a simulation: the sampling is two ``ZeroOrderHold``\\ s
and the delivery one ``SymbolicVectorSystem`` evaluated by Drake in C++.

It covers the common case only, and the ``ndi`` sensor kind builds it there:
no dropouts (``dropout_probability`` 0), no occlusion zones, and a latency
shorter than the sampling period (so the delivered sample is always the newest
or the one before it). Everything else is the Python ``NdiSensor``'s
(:func:`SymbolicNdiSensor.supports` says which). ``tests/systems/test_ndi_sensor.py``
checks that both give the same samples to the last bit, open loop and closed loop.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import Variable, if_then_else
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    Demultiplexer,
    Gain,
    Multiplexer,
    SymbolicVectorSystem,
    ZeroOrderHold,
)

from systems.ndi_sensor import NdiParameters

_SAMPLE = 5  # a held sample: x, y, psi (noisy) [m, m, rad], valid flag [-], sample time [s]


class SymbolicNdiSensor(Diagram):
    """Sampled, noisy, delayed pose measurement, without dropouts, in Drake primitives.

    Inside: ``Demultiplexer`` (state -> true pose), ``Gain`` (noise x sigma) and
    ``Adder`` (the noisy pose), a ``Multiplexer`` with a constant valid flag and
    the time, ``latest`` and ``previous``: two ``ZeroOrderHold``\\ s at the
    sampling rate (the newest sample and the one before it; both start as an
    empty slot at t = 0 with valid 0), and ``delivery``: a ``SymbolicVectorSystem``
    whose outputs are the newest held sample with t_sample + latency <= t + 1e-9
    (the test of :func:`~systems.ndi_sensor.delivered_sample`) and the time t
    that the holds latch. A ``SymbolicVectorSystem`` beside a continuous plant
    needs continuous state (Drake evaluates every subsystem's derivatives), so
    ``delivery`` has one state that stays 0 (derivative 0: exact for every
    integrator).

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
        split = builder.AddNamedSystem("true_pose", Demultiplexer([3, 3]))
        sigma = builder.AddNamedSystem("noise_scale", Gain(np.array(
            [p.position_rms / math.sqrt(2.0)] * 2 + [math.radians(p.heading_rms_deg)])))
        noisy = builder.AddNamedSystem("noisy_pose", Adder(2, 3))
        flag = builder.AddNamedSystem("valid_flag", ConstantVectorSource([1.0]))
        sample = builder.AddNamedSystem("sample", Multiplexer([3, 1, 1]))
        latest = builder.AddNamedSystem("latest", ZeroOrderHold(p.period, _SAMPLE))
        previous = builder.AddNamedSystem("previous", ZeroOrderHold(p.period, _SAMPLE))
        held = builder.AddNamedSystem("held", Multiplexer([_SAMPLE, _SAMPLE]))
        delivery = builder.AddNamedSystem("delivery", _delivery(p.latency))
        outputs = builder.AddNamedSystem("outputs", Demultiplexer([3, 1, 1]))

        builder.Connect(split.get_output_port(0), noisy.get_input_port(0))
        builder.Connect(sigma.get_output_port(0), noisy.get_input_port(1))
        builder.Connect(noisy.get_output_port(0), sample.get_input_port(0))
        builder.Connect(flag.get_output_port(0), sample.get_input_port(1))
        builder.Connect(outputs.get_output_port(2), sample.get_input_port(2))  # the time
        builder.Connect(sample.get_output_port(0), latest.get_input_port(0))
        builder.Connect(latest.get_output_port(0), previous.get_input_port(0))
        builder.Connect(latest.get_output_port(0), held.get_input_port(0))
        builder.Connect(previous.get_output_port(0), held.get_input_port(1))
        builder.Connect(held.get_output_port(0), delivery.get_input_port(0))
        builder.Connect(delivery.get_output_port(0), outputs.get_input_port(0))
        builder.ExportInput(split.get_input_port(0), "state")
        builder.ExportInput(sigma.get_input_port(0), "noise")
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


def _delivery(latency: float) -> SymbolicVectorSystem:
    """Outputs (x, y, psi, valid, t): the newest of the two held samples that is delivered
    at t (t_sample + latency <= t + 1e-9), else the older one, and the time t."""
    t = Variable("t")
    newest = [Variable(f"latest_{i}") for i in range(_SAMPLE)]
    older = [Variable(f"previous_{i}") for i in range(_SAMPLE)]
    dummy = Variable("unused_state")
    delivered = newest[4] + latency <= t + 1e-9
    return SymbolicVectorSystem(
        time=t, state=[dummy], input=newest + older, dynamics=[0.0 * dummy],
        output=[if_then_else(delivered, newest[i], older[i]) for i in range(4)] + [t])
