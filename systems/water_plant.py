"""WaterPlant: the amphibious sphere swimming, driven by four water jets."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from systems.allocation import JetParameters, allocation_matrix
from systems.hydrodynamics import SphereParameters, derivatives


class WaterPlant(LeafSystem):
    """Planar hydrodynamics of the sphere (see :mod:`systems.hydrodynamics`) with jet spin-up lag.

    Continuous state (10): eta = (x, y, psi) [m, m, rad], nu = (u, v, r)
    [m/s, m/s, rad/s], and the four actual jet thrusts [N], each following its
    command through a first-order lag T_dot = (clip(T_cmd, 0, T_max) - T) / t_jet.
    The body wrench is tau = B T (:mod:`systems.allocation`).

    .. pydrake_system::
        name: WaterPlant
        input_ports:
        - jet_thrusts
        - current (optional)
        output_ports:
        - state
        - pose

    ``jet_thrusts`` (4) are the commanded thrusts [N]; ``current`` (2) is the
    world-frame water velocity [m/s], zero when unconnected. ``state`` (6) is
    (eta, nu), ``pose`` (3) is eta.

    Args:
        sphere: hull parameters.
        jets: jet geometry and limits.
        initial_pose: default (x, y, psi) [m, m, rad].
    """

    def __init__(self, sphere: SphereParameters, jets: JetParameters,
                 initial_pose=(0.0, 0.0, 0.0)):
        super().__init__()
        self._sphere = sphere
        self._jets = jets
        self._B = allocation_matrix(jets)
        self._inverse_lag = 1.0 / jets.time_constant
        self._jet_port = self.DeclareVectorInputPort("jet_thrusts", 4)
        self._current_port = self.DeclareVectorInputPort("current", 2)
        initial = np.zeros(10)
        initial[:3] = initial_pose
        self.DeclareContinuousState(BasicVector(initial), 0, 0, 10)
        ticket = {self.xc_ticket()}
        self._state_port = self.DeclareVectorOutputPort("state", 6, self._calc_state,
                                                        prerequisites_of_calc=ticket)
        self._pose_port = self.DeclareVectorOutputPort("pose", 3, self._calc_pose,
                                                       prerequisites_of_calc=ticket)

    def get_jet_thrusts_input_port(self):
        return self._jet_port

    def get_current_input_port(self):
        return self._current_port

    def get_state_output_port(self):
        return self._state_port

    def get_pose_output_port(self):
        return self._pose_port

    def set_pose(self, context, pose) -> None:
        """Set (x, y, psi) in a context, at rest with idle jets."""
        x = np.zeros(10)
        x[:3] = pose
        context.SetContinuousState(x)

    def _calc_state(self, context, output) -> None:
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector()[:6])

    def _calc_pose(self, context, output) -> None:
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector()[:3])

    def DoCalcTimeDerivatives(self, context, derivatives_out) -> None:
        x = context.get_continuous_state_vector().CopyToVector()
        command = np.minimum(np.maximum(self._jet_port.Eval(context), 0.0), self._jets.max_thrust)
        current = self._current_port.Eval(context) if self._current_port.HasValue(context) else None
        thrust = x[6:10]
        eta_dot, nu_dot = derivatives(self._sphere, x[:3], x[3:6], self._B @ thrust, current)
        out = np.empty(10)
        out[:3] = eta_dot
        out[3:6] = nu_dot
        out[6:] = (command - thrust) * self._inverse_lag
        derivatives_out.SetFromVector(out)
