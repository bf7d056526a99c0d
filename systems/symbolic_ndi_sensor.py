"""SymbolicNdiSensor: the NdiSensor without dropouts, built from Drake primitives (C++ only).

The noise model is :class:`systems.ndi_sensor.NdiSensor`'s (and its pure
functions' :func:`~systems.ndi_sensor.noisy_pose` and
:func:`~systems.ndi_sensor.delivered_sample`): the true pose plus scaled
Gaussian noise, sampled periodically and delivered after a fixed latency. Here
no Python runs during a simulation: one ``ZeroOrderHold`` keeps the two newest
samples as sampled, and one small ``SymbolicVectorSystem`` evaluated by Drake in
C++ adds the noise and delivers them.

It covers the common case only, and the ``ndi`` sensor kind builds it there:
no dropouts (``dropout_probability`` 0), no occlusion zones, and a latency
shorter than the sampling period (so the delivered sample is always the newest
or the one before it). Everything else is the Python ``NdiSensor``'s
(:func:`SymbolicNdiSensor.supports` says which). ``tests/systems/test_symbolic_ndi_sensor.py``
checks that both give the same samples to the last bit, open loop and closed loop.
"""

from __future__ import annotations

from pydrake.symbolic import Variable, if_then_else
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Demultiplexer,
    Selector,
    SelectorParams,
    SymbolicVectorSystem,
    TrajectorySource,
    ZeroOrderHold,
)
from pydrake.trajectories import PiecewisePolynomial

from systems.inlined import InlinedSubsystem, SubsystemParts
from systems.ndi_sensor import NdiParameters, noisy_pose

#: A held sample: the true pose (x, y, psi) and the standard normal noise (3) as sampled,
#: the sample time [s] and the valid flag (1; 0 in the empty slot at the start).
_ROW = 8
_TIME, _VALID = 6, 7
_CLOCK_END = 1e12  # the clock's line t -> t ends here [s] (a TrajectorySource holds its end)


class _NdiSensorPorts:
    """The port getters of the sensor, by name (the Diagram and its inlined form)."""

    def get_state_input_port(self):
        return self.GetInputPort("state")

    def get_noise_input_port(self):
        return self.GetInputPort("noise")

    def get_measured_pose_output_port(self):
        return self.GetOutputPort("measured_pose")

    def get_measurement_valid_output_port(self):
        return self.GetOutputPort("measurement_valid")


class SymbolicNdiSensor(_NdiSensorPorts, Diagram):
    """Sampled, noisy, delayed pose measurement, without dropouts, in Drake primitives.

    Inside: ``held``, a ``ZeroOrderHold`` at the sampling rate of two rows: the
    newest sample and the one before it, each the true pose, the standard normal
    noise, the sample time and a valid flag, as sampled (both start as an empty
    slot at t = 0 with valid 0). Its input, the rows to hold next, comes from
    ``rows``, one ``Selector`` that copies the sample to take now (the pose from the
    state input, without the velocities; the noise input; ``clock``'s (t, 1)) and the
    newer held row (issue 13: one Selector instead of two Demultiplexers and a
    Multiplexer: 6.6 % fewer instructions a simulated second of the paper run).
    ``model``, a ``SymbolicVectorSystem`` of the
    held rows and the time (split by the ``Demultiplexer`` ``outputs``), delivers
    the measurement: the newer held row with t_sample + latency <= t + 1e-9 (the
    test of :func:`~systems.ndi_sensor.delivered_sample`), else the older one, as
    its pose plus sigma times its noise (:func:`~systems.ndi_sensor.noisy_pose`).

    Why this split (issue 13): sampling is copying, done only when ``held``
    samples, and a read of the measurement evaluates the small symbolic delivery
    alone, which needs neither the plant's state nor the noise source (one
    symbolic system for both, as before, was evaluated at every read and every
    sample). The delivery computes x + sigma n with the expression the single
    system had, so the samples are the same bits, non-finite values included (each
    output reads only its own row's pose and noise; an AffineSystem sampler tried on
    the way multiplied every input by its row's zeros, and one NaN velocity made
    every later measurement NaN). As before, an exactly zero component may differ
    from ``noisy_pose``'s in the sign of the zero (Drake's symbolic sum starts from
    +0.0, and with sigma 0 the noise term is dropped).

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

    ``SymbolicNdiSensor.inline(builder, name, parameters)`` builds the same leaves into a
    caller's builder instead of a nested Diagram, and returns an
    :class:`InlinedNdiSensor` with these ports (:mod:`systems.inlined`); the closed loop
    uses that form.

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
        self.require_supported(parameters)
        builder = DiagramBuilder()
        _add_sensor_systems(builder, "", parameters).export(builder)
        builder.BuildInto(self)

    @classmethod
    def inline(cls, builder: DiagramBuilder, name: str,
               parameters: NdiParameters) -> "InlinedNdiSensor":
        """The same sensor built into ``builder`` as its leaf systems (``<name>/clock``,
        ``<name>/held``, ...), not as a nested Diagram: the same samples, with less work
        per step for Drake (see :mod:`systems.inlined`).

        Raises:
            ValueError: as the constructor.
        """
        cls.require_supported(parameters)
        return InlinedNdiSensor(name, _add_sensor_systems(builder, f"{name}/", parameters))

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
    def require_supported(cls, parameters: NdiParameters) -> None:
        """Raise ValueError, saying why, when these parameters need the Python NdiSensor."""
        reason = cls.unsupported(parameters)
        if reason:
            raise ValueError(f"sensor.ndi: SymbolicNdiSensor needs {reason}; "
                             "use NdiSensor")

    @classmethod
    def supports(cls, parameters: NdiParameters) -> bool:
        """True when this sensor models ``parameters`` exactly as NdiSensor does."""
        return not cls.unsupported(parameters)


def _add_sensor_systems(builder: DiagramBuilder, prefix: str, p: NdiParameters) -> SubsystemParts:
    """Add the sensor's leaves to ``builder`` (named ``prefix`` + part) and connect them:
    the nested Diagram and the inlined form are both built here."""
    # The clock gives (t, 1): the sample time and the valid flag of every sample.
    clock = builder.AddNamedSystem(f"{prefix}clock", TrajectorySource(
        PiecewisePolynomial.FirstOrderHold([0.0, _CLOCK_END],
                                           [[0.0, _CLOCK_END], [1.0, 1.0]])))
    # The rows to hold next, in one Selector (copies only): the pose of the state, the
    # noise, the clock's (t, 1), and the newer held row (it becomes the older one).
    rows = builder.AddNamedSystem(f"{prefix}rows", Selector(SelectorParams(
        inputs=[SelectorParams.InputPortParams(name="state", size=6),
                SelectorParams.InputPortParams(name="noise", size=3),
                SelectorParams.InputPortParams(name="clock", size=2),
                SelectorParams.InputPortParams(name="held", size=2 * _ROW)],
        outputs=[SelectorParams.OutputPortParams(name="rows", selections=[
            *(SelectorParams.OutputSelection(input_port_index=0, input_offset=k)
              for k in range(3)),
            *(SelectorParams.OutputSelection(input_port_index=1, input_offset=k)
              for k in range(3)),
            *(SelectorParams.OutputSelection(input_port_index=2, input_offset=k)
              for k in range(2)),
            *(SelectorParams.OutputSelection(input_port_index=3, input_offset=k)
              for k in range(_ROW))])])))
    held = builder.AddNamedSystem(f"{prefix}held", ZeroOrderHold(p.period, 2 * _ROW))
    model = builder.AddNamedSystem(f"{prefix}model", _delivery(p))
    outputs = builder.AddNamedSystem(f"{prefix}outputs", Demultiplexer([3, 1]))
    builder.Connect(clock.get_output_port(0), rows.get_input_port(2))
    builder.Connect(rows.get_output_port(0), held.get_input_port(0))
    builder.Connect(held.get_output_port(0), rows.get_input_port(3))  # newer -> older
    builder.Connect(held.get_output_port(0), model.get_input_port(0))
    builder.Connect(model.get_output_port(0), outputs.get_input_port(0))
    return SubsystemParts(
        [clock, rows, held, model, outputs],
        {"state": rows.get_input_port(0), "noise": rows.get_input_port(1)},
        {"measured_pose": outputs.get_output_port(0),
         "measurement_valid": outputs.get_output_port(1)}, owner=held)


class InlinedNdiSensor(_NdiSensorPorts, InlinedSubsystem):
    """A :class:`SymbolicNdiSensor` built into the caller's diagram (its ``inline``): the
    same ports, its held samples in the ``<name>/held`` leaf."""

    def __init__(self, name: str, parts: SubsystemParts):
        super().__init__(name, parts.inputs, parts.outputs, parts.owner, parts.leaves)


def _delivery(p: NdiParameters) -> SymbolicVectorSystem:
    """Inputs: the newer and the older held row (:data:`_ROW` each). Outputs: the
    delivered :func:`~systems.ndi_sensor.noisy_pose` of its pose and noise, and its
    valid flag."""
    t = Variable("t")
    newer = [Variable(f"newer_{i}") for i in range(_ROW)]
    older = [Variable(f"older_{i}") for i in range(_ROW)]
    dummy = Variable("unused_state")
    delivered = newer[_TIME] + p.latency <= t + 1e-9
    # noisy_pose itself builds x + sigma n on the symbolic variables (the same expression,
    # so the same IEEE operations, as the Python sensor).
    return SymbolicVectorSystem(
        time=t, state=[dummy], input=newer + older, dynamics=[0.0 * dummy],
        output=[*(if_then_else(delivered, a, b) for a, b in zip(
                    noisy_pose(p, newer[:3], newer[3:6]), noisy_pose(p, older[:3], older[3:6]))),
                if_then_else(delivered, newer[_VALID], older[_VALID])])
