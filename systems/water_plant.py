"""WaterPlant: the amphibious sphere swimming, driven by four water jets."""

from __future__ import annotations

import numpy as np

from systems.allocation import JetParameters, allocation_matrix
from systems.hydrodynamics import SphereParameters, derivatives
from systems.plant_base import PlanarPlant


class WaterPlant(PlanarPlant):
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
        - current_acceleration (optional)
        output_ports:
        - state
        - pose
        - mode

    ``jet_thrusts`` (4) are the commanded thrusts [N]; ``current`` (2) is the
    world-frame water velocity [m/s], zero when unconnected;
    ``current_acceleration`` (2) its time derivative [m/s^2], zero when unconnected
    (connect it for a time-varying current: the accelerating water pushes the hull). ``state`` (6) is
    (eta, nu), ``pose`` (3) is eta, ``mode`` (1) is always 1 (water).

    Args:
        sphere: hull parameters.
        jets: jet geometry and limits.
        initial_pose: default (x, y, psi) [m, m, rad].
    """

    MODE = 1.0  # water

    def __init__(self, sphere: SphereParameters, jets: JetParameters,
                 initial_pose=(0.0, 0.0, 0.0)):
        super().__init__(10, initial_pose)
        self._sphere = sphere
        self._jets = jets
        self._B = allocation_matrix(jets)
        self._inverse_lag = 1.0 / jets.time_constant

    def DoCalcTimeDerivatives(self, context, derivatives_out) -> None:
        x = context.get_continuous_state_vector().CopyToVector()
        command = np.minimum(np.maximum(self._jet_port.Eval(context), 0.0), self._jets.max_thrust)
        current = self._current_port.Eval(context) if self._current_port.HasValue(context) else None
        port = self._current_acceleration_port
        acceleration = port.Eval(context) if port.HasValue(context) else None
        thrust = x[6:10]
        eta_dot, nu_dot = derivatives(self._sphere, x[:3], x[3:6], self._B @ thrust, current,
                                      acceleration)
        out = np.empty(10)
        out[:3] = eta_dot
        out[3:6] = nu_dot
        out[6:] = (command - thrust) * self._inverse_lag
        derivatives_out.SetFromVector(out)
