"""SymbolicPlanarPlant: a plant whose dynamics Drake evaluates in C++, with PlanarPlant's ports."""

from __future__ import annotations

import dataclasses

import numpy as np
from pydrake.symbolic import Expression, Variable
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import (
    Demultiplexer,
    Multiplexer,
    SymbolicVectorSystem,
)

from systems.inlined import InlinedSubsystem, SubsystemParts

#: Inputs of every symbolic plant, in the order of its symbolic input vector.
JET_INPUTS = 4  # commanded jet thrusts [N]
CURRENT_INPUTS = 2  # world-frame water velocity (vx, vy) [m/s]
CURRENT_ACCELERATION_INPUTS = 2  # its time derivative [m/s^2]


class _PlanarPlantPorts:
    """The port getters of a planar plant, by name (the Diagram and its inlined form)."""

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


class SymbolicPlanarPlant(_PlanarPlantPorts, Diagram):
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

    ``Subclass.inline(builder, name, ...)`` builds the same leaves, connected the same
    way, into a caller's builder instead of a nested Diagram, and returns an
    :class:`InlinedPlanarPlant` with these ports and methods (:mod:`systems.inlined`);
    the closed loop uses that form.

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
        builder = DiagramBuilder()
        parts = _add_plant_systems(builder, "", num_states, model, initial_pose, current,
                                   self.MODE)
        self._num_states, self._offset, self._dynamics = num_states, parts.offset, parts.owner
        parts.export(builder)
        builder.BuildInto(self)

    @classmethod
    def inline(cls, builder: DiagramBuilder, name: str, *args, **kwargs) -> "InlinedPlanarPlant":
        """The same plant built into ``builder`` as its leaf systems (``<name>/dynamics``,
        ``<name>/outputs`` and, with current ports, ``<name>/inputs``), not as a nested
        Diagram: the same values, with less work per step for Drake (see
        :mod:`systems.inlined`). The arguments are the class's own."""
        num_states, model, initial_pose, current = cls.definition(*args, **kwargs)
        parts = _add_plant_systems(builder, f"{name}/", num_states, model, initial_pose,
                                   current, cls.MODE)
        return InlinedPlanarPlant(name, parts, cls.MODE)

    @staticmethod
    def definition(*args, **kwargs):
        """(num_states, model, initial_pose, current) of a subclass's constructor arguments:
        what :meth:`inline` builds (subclasses that support it define it)."""
        raise NotImplementedError("this plant class has no inline form")

    def _rest(self, pose) -> np.ndarray:
        return rest_state(self._num_states, pose)

    def dynamics_system(self) -> SymbolicVectorSystem:
        """The SymbolicVectorSystem inside (its context holds the continuous state)."""
        return self._dynamics

    def set_pose(self, context, pose) -> None:
        """Set (x, y, psi) in this plant's context, at rest (and, in water, with idle jets)."""
        self.GetMutableSubsystemContext(self._dynamics, context).SetContinuousState(
            self._rest(pose) - self._offset)


def rest_state(num_states: int, pose) -> np.ndarray:
    """The state at rest at (x, y, psi): the pose, then zeros."""
    x = np.zeros(num_states)
    x[:3] = pose
    return x


@dataclasses.dataclass
class _PlantParts(SubsystemParts):
    """What :func:`_add_plant_systems` added: its leaves and ports, the symbolic system
    holding the state (``owner``), and the state's offset from the initial pose."""

    offset: np.ndarray


def _add_plant_systems(builder: DiagramBuilder, prefix: str, num_states: int, model,
                       initial_pose, current: bool, mode: float) -> _PlantParts:
    """Add a symbolic planar plant's leaves to ``builder`` (named ``prefix`` + part) and
    connect them: the nested Diagram and the inlined form are both built here."""
    offset = np.zeros(num_states)
    offset[:3] = [float(v) for v in initial_pose]
    has_current = bool(current)
    z = variables("x", num_states)
    jets = variables("jet", JET_INPUTS)
    if has_current:
        water = variables("current", CURRENT_INPUTS)
        water_acceleration = variables("current_acceleration", CURRENT_ACCELERATION_INPUTS)
        inputs = np.concatenate([jets, water, water_acceleration])
    else:  # still water: the equations with a zero current, and no ports for it
        water, water_acceleration = [0.0] * CURRENT_INPUTS, [0.0] * CURRENT_ACCELERATION_INPUTS
        inputs = jets
    x = np.array([z[i] + offset[i] if offset[i] else z[i] for i in range(num_states)],
                 dtype=object)
    dynamics, state_output = model(x, jets, water, water_acceleration)
    if len(dynamics) != num_states or len(state_output) != 6:
        raise ValueError("symbolic plant: expected one derivative per state and "
                         "6 state outputs")
    output = np.concatenate([np.asarray(state_output, dtype=object),
                             np.asarray(state_output[:3], dtype=object),
                             np.array([Expression(float(mode))], dtype=object)])
    system = builder.AddNamedSystem(f"{prefix}dynamics", SymbolicVectorSystem(
        state=z, input=inputs, dynamics=np.asarray(dynamics, dtype=object), output=output))
    demux = builder.AddNamedSystem(f"{prefix}outputs", Demultiplexer([6, 3, 1]))
    builder.Connect(system.get_output_port(0), demux.get_input_port(0))
    leaves = [system, demux]
    if has_current:
        mux = builder.AddNamedSystem(f"{prefix}inputs", Multiplexer(
            [JET_INPUTS, CURRENT_INPUTS, CURRENT_ACCELERATION_INPUTS]))
        builder.Connect(mux.get_output_port(0), system.get_input_port(0))
        leaves.append(mux)
        ports_in = {"jet_thrusts": mux.get_input_port(0), "current": mux.get_input_port(1),
                    "current_acceleration": mux.get_input_port(2)}
    else:
        ports_in = {"jet_thrusts": system.get_input_port(0)}
    ports_out = {"state": demux.get_output_port(0), "pose": demux.get_output_port(1),
                 "mode": demux.get_output_port(2)}
    return _PlantParts(leaves, ports_in, ports_out, owner=system, offset=offset)


class InlinedPlanarPlant(_PlanarPlantPorts, InlinedSubsystem):
    """A :class:`SymbolicPlanarPlant` built into the caller's diagram (its ``inline``):
    the same ports and methods, the continuous state in the ``<name>/dynamics`` leaf."""

    #: As SymbolicPlanarPlant: its current ports (when it has them) must be connected.
    REQUIRES_CURRENT_INPUTS = True

    def __init__(self, name: str, parts: _PlantParts, mode: float):
        super().__init__(name, parts.inputs, parts.outputs, parts.owner, parts.leaves)
        self.MODE = mode
        self._dynamics = parts.owner
        self._offset = parts.offset
        self._num_states = len(parts.offset)

    def dynamics_system(self) -> SymbolicVectorSystem:
        """The SymbolicVectorSystem (its context holds the continuous state)."""
        return self._dynamics

    def set_pose(self, context, pose) -> None:
        """Set (x, y, psi) at rest; ``context`` is the dynamics leaf's
        (:meth:`GetMyMutableContextFromRoot`)."""
        context.SetContinuousState(rest_state(self._num_states, pose) - self._offset)



def variables(name: str, size: int) -> np.ndarray:
    """``size`` fresh symbolic variables name_0 .. name_{size-1}."""
    return np.array([Variable(f"{name}_{i}") for i in range(size)], dtype=object)
