"""PlanarPlant: the ports that every plant kind shares, so a scenario can swap them."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


class PlanarPlant(LeafSystem):
    MODE: float | None = None  # constant terrain of the plant: 0 land, 1 water

    """Base of WaterPlant and LandPlant: the same input and output ports.

    .. pydrake_system::
        name: PlanarPlant
        input_ports:
        - jet_thrusts
        - current (optional)
        - current_acceleration (optional)
        output_ports:
        - state
        - pose
        - mode

    ``mode`` (1) is the terrain the plant moves in: 0 land, 1 water. A subclass
    sets the class attribute ``MODE`` to its constant mode, or leaves it None and
    declares its own ``mode`` port (the hybrid :class:`AmphibiousPlant`).

    Subclasses hold ``num_states`` continuous states whose first three are
    (x, y, psi), and map them to the 6-vector (eta, nu) in :meth:`state_vector`.

    Args:
        num_states: size of the continuous state.
        initial_pose: default (x, y, psi) [m, m, rad]; every other state starts at 0.
    """

    #: The current ports are optional: the plant tests HasValue and uses zeros itself, so
    #: MakeSimulationDiagram feeds no zero sources into them (a plant kind without this
    #: attribute gets them).
    REQUIRES_CURRENT_INPUTS = False

    def __init__(self, num_states: int, initial_pose=(0.0, 0.0, 0.0)):
        super().__init__()
        self._num_states = num_states
        self._jet_port = self.DeclareVectorInputPort("jet_thrusts", 4)
        self._current_port = self.DeclareVectorInputPort("current", 2)
        self._current_acceleration_port = self.DeclareVectorInputPort("current_acceleration", 2)
        self.DeclareContinuousState(BasicVector(self._rest(initial_pose)), 0, 0, num_states)
        ticket = {self.xc_ticket()}
        self._state_port = self.DeclareVectorOutputPort("state", 6, self._calc_state,
                                                        prerequisites_of_calc=ticket)
        self._pose_port = self.DeclareVectorOutputPort("pose", 3, self._calc_pose,
                                                       prerequisites_of_calc=ticket)
        if self.MODE is not None:
            self._constant_mode_port = self.DeclareVectorOutputPort(
                "mode", 1, lambda context, output: output.SetFromVector([self.MODE]),
                prerequisites_of_calc={self.nothing_ticket()})

    def _rest(self, pose) -> np.ndarray:
        x = np.zeros(self._num_states)
        x[:3] = pose
        return x

    def get_jet_thrusts_input_port(self):
        return self._jet_port

    def get_current_input_port(self):
        return self._current_port

    def get_current_acceleration_input_port(self):
        return self._current_acceleration_port

    def get_state_output_port(self):
        return self._state_port

    def get_pose_output_port(self):
        return self._pose_port

    def set_pose(self, context, pose) -> None:
        """Set (x, y, psi) in a context, at rest (and, in water, with idle jets)."""
        context.SetContinuousState(self._rest(pose))

    def state_vector(self, x: np.ndarray) -> np.ndarray:
        """(x, y, psi, u, v, r) from the continuous state."""
        return x[:6]

    def _calc_state(self, context, output) -> None:
        output.SetFromVector(self.state_vector(context.get_continuous_state_vector().CopyToVector()))

    def _calc_pose(self, context, output) -> None:
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector()[:3])
