"""SymbolicPlanarPlant: a plant whose dynamics Drake evaluates in C++, with PlanarPlant's ports."""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import Expression, Variable
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Demultiplexer,
    Multiplexer,
    SymbolicVectorSystem,
)

#: Inputs of every symbolic plant, in the order of its symbolic input vector.
JET_INPUTS = 4  # commanded jet thrusts [N]
CURRENT_INPUTS = 2  # world-frame water velocity (vx, vy) [m/s]
CURRENT_ACCELERATION_INPUTS = 2  # its time derivative [m/s^2]


class SymbolicPlanarPlant(Diagram):
    """A ``SymbolicVectorSystem`` with continuous state, wrapped to have a planar plant's ports.

    The dynamics and outputs are symbolic expressions, evaluated by Drake in C++
    on every derivative call: no Python runs inside the integrator. A Multiplexer
    gathers the two input ports into the symbolic input vector, and a
    Demultiplexer splits its output into ``state`` and ``pose``.

    .. pydrake_system::
        name: SymbolicPlanarPlant
        input_ports:
        - jet_thrusts
        - current
        - current_acceleration
        output_ports:
        - state
        - pose
        - mode

    ``jet_thrusts`` (4) are the commanded thrusts [N]; ``current`` (2) is the
    world-frame water velocity [m/s], ``current_acceleration`` (2) its time
    derivative [m/s^2]. Unlike the Python plants' optional ports, both must be
    connected (``MakeSimulationDiagram`` connects zero sources for a steady
    current): a symbolic system cannot test whether an input is connected.
    With ``current=False`` (still water: the scenario has no current) the plant
    has neither port, and its equations are built with a zero current, so
    Drake evaluates fewer operations: the same values, as x + 0 = x and
    x * 0 = 0 exactly (``tests/systems/test_symbolic_plants.py`` checks both
    variants against each other).
    ``state`` (6) is (x, y, psi, u, v, r), ``pose`` (3) is (x, y, psi), ``mode`` (1)
    the subclass's constant ``MODE`` (0 land, 1 water): all three from the one
    symbolic output, split by a ``Demultiplexer``.

    The symbolic state holds the pose relative to ``initial_pose`` (a
    ``SymbolicVectorSystem`` starts at zero, so a default context then has the
    plant at its initial pose, like the Python plants); ``model`` sees the absolute
    state. Its equations do not depend on x and y, so only psi's offset enters them.

    Args:
        num_states: size of the continuous state (the first three are x, y, psi).
        model: ``model(x, jets, current, current_acceleration) -> (dynamics,
            state_output)`` with x the absolute state (expressions), the others the
            input variables (4, 2 and 2); dynamics has one expression per state,
            state_output 6.
        initial_pose: default (x, y, psi) [m, m, rad]; every other state starts at 0.
        current: with the ``current`` and ``current_acceleration`` input ports (True),
            or for still water without them (False).
    """

    MODE: float = 1.0  # the terrain the plant moves in: 0 land, 1 water (subclasses set it)
    #: Its current ports (when it has them) must be connected: MakeSimulationDiagram feeds
    #: zeros into those left open.
    REQUIRES_CURRENT_INPUTS = True

    def __init__(self, num_states: int, model, initial_pose=(0.0, 0.0, 0.0), current=True):
        super().__init__()
        self._num_states = num_states
        self._offset = np.zeros(num_states)
        self._offset[:3] = [float(v) for v in initial_pose]
        self._has_current = bool(current)
        z = variables("x", num_states)
        jets = variables("jet", JET_INPUTS)
        if self._has_current:
            water = variables("current", CURRENT_INPUTS)
            water_acceleration = variables("current_acceleration", CURRENT_ACCELERATION_INPUTS)
            inputs = np.concatenate([jets, water, water_acceleration])
        else:  # still water: the equations with a zero current, and no ports for it
            water, water_acceleration = [0.0] * CURRENT_INPUTS, [0.0] * CURRENT_ACCELERATION_INPUTS
            inputs = jets
        x = np.array([z[i] + self._offset[i] if self._offset[i] else z[i]
                      for i in range(num_states)], dtype=object)
        dynamics, state_output = model(x, jets, water, water_acceleration)
        if len(dynamics) != num_states or len(state_output) != 6:
            raise ValueError("symbolic plant: expected one derivative per state and "
                             "6 state outputs")
        output = np.concatenate([np.asarray(state_output, dtype=object),
                                 np.asarray(state_output[:3], dtype=object),
                                 np.array([Expression(float(self.MODE))], dtype=object)])
        builder = DiagramBuilder()
        self._dynamics = builder.AddNamedSystem("dynamics", SymbolicVectorSystem(
            state=z, input=inputs, dynamics=np.asarray(dynamics, dtype=object), output=output))
        demux = builder.AddNamedSystem("outputs", Demultiplexer([6, 3, 1]))
        builder.Connect(self._dynamics.get_output_port(0), demux.get_input_port(0))
        if self._has_current:
            mux = builder.AddNamedSystem("inputs", Multiplexer(
                [JET_INPUTS, CURRENT_INPUTS, CURRENT_ACCELERATION_INPUTS]))
            builder.Connect(mux.get_output_port(0), self._dynamics.get_input_port(0))
            builder.ExportInput(mux.get_input_port(0), "jet_thrusts")
            builder.ExportInput(mux.get_input_port(1), "current")
            builder.ExportInput(mux.get_input_port(2), "current_acceleration")
        else:
            builder.ExportInput(self._dynamics.get_input_port(0), "jet_thrusts")
        builder.ExportOutput(demux.get_output_port(0), "state")
        builder.ExportOutput(demux.get_output_port(1), "pose")
        builder.ExportOutput(demux.get_output_port(2), "mode")
        builder.BuildInto(self)

    def _rest(self, pose) -> np.ndarray:
        x = np.zeros(self._num_states)
        x[:3] = pose
        return x

    def get_jet_thrusts_input_port(self):
        return self.GetInputPort("jet_thrusts")

    def get_current_input_port(self):
        """The current's input port (a plant built with ``current=False`` has none)."""
        return self.GetInputPort("current")

    def get_current_acceleration_input_port(self):
        return self.GetInputPort("current_acceleration")

    def get_state_output_port(self):
        return self.GetOutputPort("state")

    def get_pose_output_port(self):
        return self.GetOutputPort("pose")

    def get_mode_output_port(self):
        return self.GetOutputPort("mode")

    def dynamics_system(self) -> SymbolicVectorSystem:
        """The SymbolicVectorSystem inside (its context holds the continuous state)."""
        return self._dynamics

    def set_pose(self, context, pose) -> None:
        """Set (x, y, psi) in this plant's context, at rest (and, in water, with idle jets)."""
        self.GetMutableSubsystemContext(self._dynamics, context).SetContinuousState(
            self._rest(pose) - self._offset)


def variables(name: str, size: int) -> np.ndarray:
    """``size`` fresh symbolic variables name_0 .. name_{size-1}."""
    return np.array([Variable(f"{name}_{i}") for i in range(size)], dtype=object)
