"""InlinedSubsystem: a subsystem added to the caller's diagram as its leaf systems, not nested.

A ``Diagram`` inside a ``Diagram`` costs Drake work on every integration step:
the nested context's state is a ``Supervector`` of ``Supervector`` s, every
derivative, event and cache invalidation recurses through one more level, and
every exported port is one more dependency hop. Our symbolic plant and sensor
are small diagrams of Drake primitives; added to the closed loop as their
leaves instead, the paper water run takes about 6 % fewer instructions
(callgrind, 10 s: 266.5 M nested, 249.5 M with both inlined; issue 13).

An ``InlinedSubsystem`` is what such a subsystem's factory returns in place of
the ``Diagram``: a handle with the ports of the diagram it replaces, by the same
names (``HasInputPort``, ``GetInputPort``, ``HasOutputPort``, ``GetOutputPort``),
so that ``diagrams.simulation.MakeSimulationDiagram`` connects it as it would
the diagram. Its leaves are named ``<name>/<part>`` in the caller's builder.
The diagram classes stay (``SymbolicWaterPlant(...)``, ``SymbolicNdiSensor(...)``
build the nested form, for use on their own); ``Class.inline(builder, name, ...)``
builds the same leaves, connected the same way, into ``builder``, so both give
the same values to the last bit (``tests/systems/test_inlined.py``).

The handle is not a ``System``: there is no subsystem named ``<name>`` in the
built diagram (``GetSubsystemByName("plant")`` finds nothing; use
``SimulationDiagram.systems["plant"]``), and an output port is evaluated in the
context of the leaf that owns it: ``port.Eval(port.get_system().GetMyContextFromRoot(root))``
(``diagrams.simulation.eval_output(port, root)``).
"""

from __future__ import annotations

import dataclasses

from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort, System


@dataclasses.dataclass
class SubsystemParts:
    """The leaves a subsystem's build function added to a builder, and its ports by name:
    what the nested Diagram exports and what an :class:`InlinedSubsystem` hands out."""

    leaves: list[System]
    inputs: dict[str, InputPort]
    outputs: dict[str, OutputPort]
    owner: System  # the leaf that holds the subsystem's state

    def export(self, builder: DiagramBuilder) -> None:
        """Export every port under its name (for the nested Diagram, before BuildInto)."""
        for name, port in self.inputs.items():
            builder.ExportInput(port, name)
        for name, port in self.outputs.items():
            builder.ExportOutput(port, name)


class InlinedSubsystem:
    """The named ports and leaf systems of a subsystem built into the caller's DiagramBuilder.

    Args:
        name: the subsystem's name (its leaves are named ``<name>/<part>``).
        inputs: its input ports by name, each a port of one of its leaves.
        outputs: its output ports by name, each a port of one of its leaves.
        owner: the leaf that holds the subsystem's state (whose context
            :meth:`GetMyContextFromRoot` returns).
        leaves: every leaf system it added, in the order it added them.
    """

    def __init__(self, name: str, inputs: dict[str, InputPort], outputs: dict[str, OutputPort],
                 owner: System, leaves: list[System]):
        self._name = name
        self._inputs = dict(inputs)
        self._outputs = dict(outputs)
        self._owner = owner
        self._leaves = list(leaves)

    def get_name(self) -> str:
        return self._name

    def leaf_systems(self) -> list[System]:
        """The leaf systems this subsystem added to the builder."""
        return list(self._leaves)

    def ports(self) -> list[InputPort | OutputPort]:
        """Every input port, then every output port."""
        return [*self._inputs.values(), *self._outputs.values()]

    def num_input_ports(self) -> int:
        return len(self._inputs)

    def num_output_ports(self) -> int:
        return len(self._outputs)

    def HasInputPort(self, name: str) -> bool:  # noqa: N802 (Drake's names)
        return name in self._inputs

    def HasOutputPort(self, name: str) -> bool:  # noqa: N802
        return name in self._outputs

    def GetInputPort(self, name: str) -> InputPort:  # noqa: N802
        if name not in self._inputs:
            raise ValueError(f"{self._name}: no input port named {name!r}; it has "
                             f"{', '.join(self._inputs) or 'none'}")
        return self._inputs[name]

    def GetOutputPort(self, name: str) -> OutputPort:  # noqa: N802
        if name not in self._outputs:
            raise ValueError(f"{self._name}: no output port named {name!r}; it has "
                             f"{', '.join(self._outputs) or 'none'}")
        return self._outputs[name]

    def GetMyContextFromRoot(self, root_context):  # noqa: N802
        """The context of the leaf that holds the subsystem's state."""
        return self._owner.GetMyContextFromRoot(root_context)

    def GetMyMutableContextFromRoot(self, root_context):  # noqa: N802
        return self._owner.GetMyMutableContextFromRoot(root_context)

    def __repr__(self) -> str:
        return (f"<{type(self).__name__} {self._name!r}: "
                f"{', '.join(s.get_name() for s in self._leaves)}>")
