"""SymbolicWaterPlant: the WaterPlant's hydrodynamics as symbolic expressions, evaluated in C++."""

from __future__ import annotations

import numpy as np
from pydrake.symbolic import cos, max, min, sin, sqrt

from systems.allocation import JetParameters, allocation_matrix
from systems.hydrodynamics import SphereParameters, derivatives
from systems.symbolic_plant_base import SymbolicPlanarPlant


def water_dynamics(sphere: SphereParameters, jets: JetParameters, x, command, current,
                   current_acceleration):
    """Time derivative of the water plant's 10 states, for floats or symbolic expressions.

    The same equations as :func:`systems.hydrodynamics.derivatives` (the pure
    reference, tested against this) plus the jet lag of
    :class:`systems.water_plant.WaterPlant`, written with the functions of
    ``pydrake.symbolic`` (which also accept floats).
    """
    p = sphere
    B = allocation_matrix(jets)
    psi, u, v, r = x[2], x[3], x[4], x[5]
    thrust = x[6:10]
    tau = [sum(B[row, i] * thrust[i] for i in range(4)) for row in range(3)]
    c, s = cos(psi), sin(psi)
    uc, vc = c * current[0] + s * current[1], -s * current[0] + c * current[1]
    # The accelerating water's push (Froude-Krylov plus added mass), in the body frame.
    inertia = p.water_density * p.volume + p.added_mass  # rho V + a [kg]
    ax, ay = current_acceleration[0], current_acceleration[1]
    fx, fy = inertia * (c * ax + s * ay), inertia * (-s * ax + c * ay)
    ur, vr = u - uc, v - vc
    total_mass = p.mass + p.added_mass
    k = p.linear_damping + p.quadratic_damping * sqrt(ur * ur + vr * vr)
    yaw_damping = p.yaw_linear_damping + p.yaw_quadratic_damping * abs(r)
    inverse_lag = 1.0 / jets.time_constant
    # With equal surge and sway added mass the Coriolis and current terms of the
    # reference, m v r + a v_r r + a r v_c, sum to (m + a) v r (and likewise in sway):
    # the same equations with fewer operations for Drake to evaluate.
    return [
        c * u - s * v,
        s * u + c * v,
        r,
        (tau[0] - k * ur + fx) / total_mass + v * r,
        (tau[1] - k * vr + fy) / total_mass - u * r,
        (tau[2] - yaw_damping * r) / p.yaw_inertia,
        *((min(max(command[i], 0.0), jets.max_thrust) - thrust[i]) * inverse_lag
          for i in range(4)),
    ]


class SymbolicWaterPlant(SymbolicPlanarPlant):
    """The WaterPlant's model (:class:`systems.water_plant.WaterPlant`) as a SymbolicVectorSystem.

    Continuous state (10): (x, y, psi), (u, v, r) and the four actual jet
    thrusts, with the same equations as the Python WaterPlant (Fossen's 3-DOF
    model of :mod:`systems.hydrodynamics` and the first-order jet spin-up),
    but evaluated by Drake in C++: ``tests/systems/test_symbolic_plants.py``
    checks its derivatives against the pure functions and its trajectory against
    the Python WaterPlant's.

    .. pydrake_system::
        name: SymbolicWaterPlant
        input_ports:
        - jet_thrusts
        - current
        - current_acceleration
        output_ports:
        - state
        - pose
        - mode

    ``current`` and ``current_acceleration`` must be connected (zero for a steady
    current); with ``current=False`` (still water) the plant has neither; see
    :class:`systems.symbolic_plant_base.SymbolicPlanarPlant`.

    Args:
        sphere: hull parameters.
        jets: jet geometry and limits.
        initial_pose: default (x, y, psi) [m, m, rad].
        current: with the current's input ports (True), or still water (False).
    """

    MODE = 1.0  # water

    def __init__(self, sphere: SphereParameters, jets: JetParameters,
                 initial_pose=(0.0, 0.0, 0.0), current: bool = True):
        super().__init__(*self.definition(sphere, jets, initial_pose, current))

    @staticmethod
    def definition(sphere: SphereParameters, jets: JetParameters,
                   initial_pose=(0.0, 0.0, 0.0), current: bool = True):
        """(num_states, model, initial_pose, current) for these arguments: what the Diagram
        and :meth:`inline` (``SymbolicWaterPlant.inline(builder, name, sphere, jets, ...)``)
        build."""
        return (10, lambda x, command, current, acceleration: (
            water_dynamics(sphere, jets, x, command, current, acceleration), x[:6]),
            initial_pose, current)


def reference_derivatives(sphere: SphereParameters, jets: JetParameters, x, command,
                          current, current_acceleration) -> np.ndarray:
    """The same 10 derivatives from the pure functions: the reference the tests compare with.

    :func:`systems.hydrodynamics.derivatives` for (eta, nu) and the jet lag of
    :class:`systems.water_plant.WaterPlant`.
    """
    x = np.asarray(x, dtype=float)
    eta_dot, nu_dot = derivatives(sphere, x[:3], x[3:6], allocation_matrix(jets) @ x[6:10],
                                  np.asarray(current, dtype=float),
                                  np.asarray(current_acceleration, dtype=float))
    clipped = np.clip(np.asarray(command, dtype=float), 0.0, jets.max_thrust)
    return np.concatenate([eta_dot, nu_dot, (clipped - x[6:10]) / jets.time_constant])
