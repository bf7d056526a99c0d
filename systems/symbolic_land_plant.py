"""SymbolicLandPlant: the LandPlant's crawling model as symbolic expressions, evaluated in C++."""

from __future__ import annotations

import math

import numpy as np
from pydrake.symbolic import Expression, cos, if_then_else, max, min, sin, sqrt

from systems.allocation import JetParameters, allocation_matrix
from systems.hydrodynamics import SphereParameters
from systems.land_plant import LandParameters, gait_command
from systems.symbolic_plant_base import SymbolicPlanarPlant


def _terminal(force, linear: float, quadratic: float):
    """Symbolic :func:`systems.hydrodynamics.terminal_speed` (and ``terminal_yaw_rate``)."""
    f = abs(force)
    magnitude = f / linear if quadratic == 0 else (
        (-linear + sqrt(linear * linear + 4 * quadratic * f)) / (2 * quadratic))
    return if_then_else(force >= 0, magnitude, -magnitude)


def land_dynamics(sphere: SphereParameters, jets: JetParameters, land: LandParameters, x,
                  command):
    """Time derivative of the land plant's 5 states (symbolic), as in LandPlant."""
    B = allocation_matrix(jets)
    clipped = [min(max(command[i], 0.0), jets.max_thrust) for i in range(4)]
    surge = sum(B[0, i] * clipped[i] for i in range(4))
    moment = sum(B[2, i] * clipped[i] for i in range(4))
    u_cmd = _terminal(surge, sphere.linear_damping, sphere.quadratic_damping)
    r_cmd = _terminal(moment, sphere.yaw_linear_damping, sphere.yaw_quadratic_damping)
    u_cmd = min(max(u_cmd, -land.max_speed), land.max_speed)
    r_cmd = min(max(r_cmd, -land.max_turn_rate), land.max_turn_rate)
    psi, u, r = x[2], x[3], x[4]
    return [u * cos(psi), u * sin(psi), r, (u_cmd - u) / land.speed_time_constant,
            (r_cmd - r) / land.turn_time_constant]


class SymbolicLandPlant(SymbolicPlanarPlant):
    """The LandPlant's model (:class:`systems.land_plant.LandPlant`) as a SymbolicVectorSystem.

    Continuous state (5): (x, y, psi), surge speed u and turn rate r; the gait
    commands are :func:`systems.land_plant.gait_command` of the jet wrench,
    written symbolically. ``tests/systems/test_symbolic_plants.py`` checks the
    derivatives against the pure functions and the Python LandPlant.

    .. pydrake_system::
        name: SymbolicLandPlant
        input_ports:
        - jet_thrusts
        - current (ignored)
        - current_acceleration (ignored)
        output_ports:
        - state
        - pose
        - mode

    ``state`` (6) is (x, y, psi, u, v = 0, r). ``current`` and
    ``current_acceleration`` must be connected (any value; the crawler ignores
    them); with ``current=False`` the plant has neither port, see
    :class:`systems.symbolic_plant_base.SymbolicPlanarPlant`.

    Args:
        sphere: the hull parameters the gait mapping uses.
        jets: jet geometry and limits.
        land: gait limits and response.
        initial_pose: default (x, y, psi) [m, m, rad].
        current: with the (ignored) current input ports (True), or without (False).
    """

    MODE = 0.0  # land

    def __init__(self, sphere: SphereParameters, jets: JetParameters, land: LandParameters,
                 initial_pose=(0.0, 0.0, 0.0), current: bool = True):
        super().__init__(*self.definition(sphere, jets, land, initial_pose, current))

    @staticmethod
    def definition(sphere: SphereParameters, jets: JetParameters, land: LandParameters,
                   initial_pose=(0.0, 0.0, 0.0), current: bool = True):
        """(num_states, model, initial_pose, current) for these arguments: what the Diagram
        and :meth:`inline` (``SymbolicLandPlant.inline(builder, name, sphere, jets, land,
        ...)``) build."""
        return (5, lambda x, command, current, acceleration: (
            land_dynamics(sphere, jets, land, x, command),
            [x[0], x[1], x[2], x[3], Expression(0.0), x[4]]), initial_pose, current)


def reference_derivatives(sphere: SphereParameters, jets: JetParameters, land: LandParameters,
                          x, command) -> np.ndarray:
    """The same 5 derivatives from the pure functions: the reference the tests compare with."""
    clipped = np.clip(np.asarray(command, dtype=float), 0.0, jets.max_thrust)
    u_cmd, r_cmd = gait_command(sphere, land, allocation_matrix(jets) @ clipped)
    psi, u, r = x[2], x[3], x[4]
    return np.array([u * math.cos(psi), u * math.sin(psi), r,
                     (u_cmd - u) / land.speed_time_constant, (r_cmd - r) / land.turn_time_constant])
