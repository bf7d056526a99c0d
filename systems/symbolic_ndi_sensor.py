"""SymbolicNdiSensor: the NdiSensor without dropouts, built from Drake primitives (C++ only).

The noise model is :class:`systems.ndi_sensor.NdiSensor`'s (and its pure
functions' :func:`~systems.ndi_sensor.noisy_pose` and
:func:`~systems.ndi_sensor.delivered_sample`): the true pose plus scaled
Gaussian noise, sampled periodically and delivered after a fixed latency. Here
no Python runs during a simulation: the noise and the sampling are a linear map
(an ``AffineSystem``) latched by one ``ZeroOrderHold`` of two samples, and the
delivery is one small ``SymbolicVectorSystem`` evaluated by Drake in C++.

It covers the common case only, and the ``ndi`` sensor kind builds it there:
no dropouts (``dropout_probability`` 0), no occlusion zones, and a latency
shorter than the sampling period (so the delivered sample is always the newest
or the one before it). Everything else is the Python ``NdiSensor``'s
(:func:`SymbolicNdiSensor.supports` says which). ``tests/systems/test_symbolic_ndi_sensor.py``
checks that both give the same samples to the last bit, open loop and closed loop.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import Variable, if_then_else
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    AffineSystem,
    Demultiplexer,
    Multiplexer,
    SymbolicVectorSystem,
    TrajectorySource,
    ZeroOrderHold,
)
from pydrake.trajectories import PiecewisePolynomial

from systems.ndi_sensor import NdiParameters

_SAMPLE = 5  # a held sample: x, y, psi (noisy) [m, m, rad], valid flag [-], sample time [s]
_CLOCK_END = 1e12  # the clock's line t -> t ends here [s] (a TrajectorySource holds its end)


class SymbolicNdiSensor(Diagram):
    """Sampled, noisy, delayed pose measurement, without dropouts, in Drake primitives.

    Inside: ``held``, a ``ZeroOrderHold`` at the sampling rate of two rows
    (x, y, psi, valid, t_sample): the newest sample and the one before it (both
    start as an empty slot at t = 0 with valid 0). Its input, the rows to hold
    next, is ``sampler``: an ``AffineSystem`` with no state (fed by the
    ``Multiplexer`` ``inputs``) that gives the sample to take now (the true pose
    plus sigma times the noise, :func:`~systems.ndi_sensor.noisy_pose`; valid 1;
    the time t, from ``clock``), then the newer held row. ``model``, a
    ``SymbolicVectorSystem`` of the held rows and the time (split by the
    ``Demultiplexer`` ``outputs``), delivers the measurement: the newer held row
    with t_sample + latency <= t + 1e-9 (the test of
    :func:`~systems.ndi_sensor.delivered_sample`), else the older one.

    Why this split (issue 13): the rows to hold are linear in the inputs, so Drake
    computes them with one matrix product, and only when ``held`` samples; a read
    of the measurement evaluates the symbolic delivery alone, which needs neither
    the plant's state nor the noise (7 % fewer instructions in the paper water
    run than one symbolic system for both). The matrix has one nonzero per
    product, so each entry is the same IEEE operation as the Python sensor's
    (x + sigma n; the other terms add exact zeros): the same bits.

    ``clock`` is a ``TrajectorySource`` of the line t -> t, exact for times in
    [0, 1e12] s (a simulation starting at a negative time needs NdiSensor). A
    ``SymbolicVectorSystem`` beside a continuous plant needs continuous state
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
        clock = builder.AddNamedSystem("clock", TrajectorySource(
            PiecewisePolynomial.FirstOrderHold([0.0, _CLOCK_END], [[0.0, _CLOCK_END]])))
        inputs = builder.AddNamedSystem("inputs", Multiplexer([6, 3, 1, 2 * _SAMPLE]))
        sampler = builder.AddNamedSystem("sampler", _sampler(p))
        held = builder.AddNamedSystem("held", ZeroOrderHold(p.period, 2 * _SAMPLE))
        model = builder.AddNamedSystem("model", _delivery(p))
        outputs = builder.AddNamedSystem("outputs", Demultiplexer([3, 1]))
        builder.Connect(clock.get_output_port(0), inputs.get_input_port(2))
        builder.Connect(inputs.get_output_port(0), sampler.get_input_port(0))
        builder.Connect(sampler.get_output_port(0), held.get_input_port(0))
        builder.Connect(held.get_output_port(0), inputs.get_input_port(3))
        builder.Connect(held.get_output_port(0), model.get_input_port(0))
        builder.Connect(model.get_output_port(0), outputs.get_input_port(0))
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


def sampler_matrices(p: NdiParameters) -> tuple[np.ndarray, np.ndarray]:
    """(D, y0) of the sampler: rows to hold = D u + y0, u = (state (6), noise (3), t,
    newer row (5), older row (5)); the rows: (x, y, psi) + sigma * noise, 1, t, then
    the newer row. One nonzero product per entry (see the class docstring)."""
    sigma_xy, sigma_psi = p.position_rms / math.sqrt(2.0), math.radians(p.heading_rms_deg)
    D = np.zeros((2 * _SAMPLE, 6 + 3 + 1 + 2 * _SAMPLE))
    for i, sigma in enumerate((sigma_xy, sigma_xy, sigma_psi)):
        D[i, i] = 1.0  # the true x, y, psi ...
        D[i, 6 + i] = sigma  # ... plus sigma times the noise
    D[4, 9] = 1.0  # the sample time
    for i in range(_SAMPLE):
        D[_SAMPLE + i, 10 + i] = 1.0  # the newer row becomes the older
    y0 = np.zeros(2 * _SAMPLE)
    y0[3] = 1.0  # valid
    return D, y0


def _sampler(p: NdiParameters) -> AffineSystem:
    """The stateless AffineSystem y = D u + y0 of :func:`sampler_matrices`."""
    D, y0 = sampler_matrices(p)
    rows, inputs = D.shape
    return AffineSystem(np.zeros((0, 0)), np.zeros((0, inputs)), np.zeros(0),
                        np.zeros((rows, 0)), D, y0)


def _delivery(p: NdiParameters) -> SymbolicVectorSystem:
    """Inputs: the newer and the older held row (5 each). Outputs: the delivered
    (x, y, psi) and valid flag."""
    t = Variable("t")
    newer = [Variable(f"newer_{i}") for i in range(_SAMPLE)]
    older = [Variable(f"older_{i}") for i in range(_SAMPLE)]
    dummy = Variable("unused_state")
    delivered = newer[4] + p.latency <= t + 1e-9
    return SymbolicVectorSystem(
        time=t, state=[dummy], input=newer + older, dynamics=[0.0 * dummy],
        output=[if_then_else(delivered, newer[i], older[i]) for i in range(4)])
