"""AmphibiousPlant: the sphere swims in water and crawls on land, switching at the shoreline."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import (
    BasicVector,
    UnrestrictedUpdateEvent,
    WitnessFunctionDirection,
)

from systems.allocation import JetParameters, allocation_matrix
from systems.amphibious import LAND, WATER, AmphibiousParameters, Shoreline
from systems.hydrodynamics import SphereParameters, derivatives
from systems.land_plant import LandParameters, gait_command
from systems.plant_base import PlanarPlant

#: Discrete state: mode (LAND 0 / WATER 1), time [s] and centre (x, y) [m] of the last
#: switch, crossings so far, witness firings so far.
_MODE, _SWITCH_TIME, _SWITCH_X, _SWITCH_Y, _CROSSINGS, _FIRINGS = 0, 1, 2, 3, 4, 5
_NEVER = -1e9  # [s], "no switch yet"


class AmphibiousPlant(PlanarPlant):
    """A hybrid plant: Fossen hydrodynamics in water, the crawling gait on land.

    Continuous state (10), the water plant's: eta = (x, y, psi) [m, m, rad],
    nu = (u, v, r) [m/s, m/s, rad/s] and the four jet thrusts [N] with their
    first-order spin-up lag. The mode (LAND 0, WATER 1) is discrete state owned
    by the plant:

    - **water**: M nu_dot + C(nu) nu + D(nu) nu = tau, as :class:`WaterPlant`
      (:mod:`systems.hydrodynamics`), with the optional current;
    - **land**: the gait of :class:`LandPlant`: the jet wrench sets the surge speed
      and turn rate it would give in water, clipped to the gait limits
      (``plant.land``), with first-order response; the legs stop side-slip with
      the lag ``sway_time_constant``; the current is ignored;
    - **crossing**: for ``crossing_time`` seconds after each switch, whichever the
      new mode, the legs fold or unfold in the shallows: the robot moves with the
      land gait, its speed limited to ``crossing_speed_fraction`` of the land
      speed limit.

    The switch is a hybrid event: a witness function on the signed distance from
    the centre to the shoreline (positive in water) fires when it crosses zero,
    and an unrestricted update sets the mode from the side the centre is on,
    stamps the switch time and counts the crossing. The continuous state is left
    untouched, so position, velocity and thrusts are continuous across it; only
    the vector field changes. Witness isolation needs an error-controlled
    integrator with the context's accuracy set (``diagrams.simulation.run`` does
    so when ``simulator_config.use_error_control`` is true); with a fixed step
    the event fires at the end of the step that crossed.

    On a map without water the robot simply stays on land.

    .. pydrake_system::
        name: AmphibiousPlant
        input_ports:
        - jet_thrusts
        - current (optional)
        - current_acceleration (optional)
        output_ports:
        - state
        - pose
        - mode

    ``state`` (6) is (eta, nu), ``pose`` (3) is eta, ``mode`` (1) is 0 on land
    and 1 in water.

    Args:
        sphere: hull parameters.
        jets: jet geometry and limits.
        land: gait limits.
        amphibious: the crossing's duration and slow-down.
        water: the water region (shapely geometry) or None.
        initial_pose: default (x, y, psi) [m, m, rad]; the mode starts from its terrain.
    """

    def __init__(self, sphere: SphereParameters, jets: JetParameters, land: LandParameters,
                 amphibious: AmphibiousParameters, water, initial_pose=(0.0, 0.0, 0.0)):
        super().__init__(10, initial_pose)
        self._sphere = sphere
        self._jets = jets
        self._land = land
        self._amphibious = amphibious
        self._shore = Shoreline(water)
        self._B = allocation_matrix(jets)
        self._inverse_lag = 1.0 / jets.time_constant
        mode = self._shore.mode_at(initial_pose[0], initial_pose[1])
        self._mode_index = self.DeclareDiscreteState(
            BasicVector([mode, _NEVER, math.nan, math.nan, 0.0, 0.0]))
        self._mode_port = self.DeclareVectorOutputPort(
            "mode", 1, self._calc_mode,
            prerequisites_of_calc={self.discrete_state_ticket(self._mode_index)})
        self._witness = None
        if self._shore.water is not None:
            self._witness = self.MakeWitnessFunction(
                "shoreline", WitnessFunctionDirection.kCrossesZero, self._signed_distance,
                UnrestrictedUpdateEvent(self._switch))

    def get_mode_output_port(self):
        return self._mode_port

    @property
    def shoreline(self) -> Shoreline:
        return self._shore

    # ------------------------------------------------------------------ hybrid event

    def DoGetWitnessFunctions(self, context):
        return [self._witness] if self._witness is not None else []

    def _signed_distance(self, context) -> float:
        x = context.get_continuous_state_vector()
        return self._shore.signed_distance(x[0], x[1])

    def _switch(self, context, event, state) -> None:
        x = context.get_continuous_state_vector()
        values = context.get_discrete_state(self._mode_index).get_value().copy()
        d = self._shore.signed_distance(x[0], x[1])
        new = WATER if d > 0 else LAND if d < 0 else 1.0 - values[_MODE]
        values[_FIRINGS] += 1
        if new != values[_MODE]:
            values[_MODE] = new
            values[_SWITCH_TIME] = context.get_time()
            values[_SWITCH_X], values[_SWITCH_Y] = x[0], x[1]
            values[_CROSSINGS] += 1
        state.get_mutable_discrete_state(self._mode_index).SetFromVector(values)

    def mode(self, context) -> float:
        """The mode (LAND 0, WATER 1) in a context."""
        return float(context.get_discrete_state(self._mode_index).get_value()[_MODE])

    def crossings(self, context) -> int:
        """Number of mode switches so far."""
        return int(context.get_discrete_state(self._mode_index).get_value()[_CROSSINGS])

    def firings(self, context) -> int:
        """Number of times the shoreline witness fired so far."""
        return int(context.get_discrete_state(self._mode_index).get_value()[_FIRINGS])

    def last_switch(self, context) -> tuple[float, float, float]:
        """(time [s], x [m], y [m]) of the last switch (time -1e9 and NaN before any)."""
        values = context.get_discrete_state(self._mode_index).get_value()
        return float(values[_SWITCH_TIME]), float(values[_SWITCH_X]), float(values[_SWITCH_Y])

    def set_pose(self, context, pose) -> None:
        """Set (x, y, psi) at rest, with the mode of that terrain and no switch yet."""
        super().set_pose(context, pose)
        context.get_mutable_discrete_state(self._mode_index).SetFromVector(
            [self._shore.mode_at(pose[0], pose[1]), _NEVER, math.nan, math.nan, 0.0, 0.0])

    def _calc_mode(self, context, output) -> None:
        output.SetFromVector([self.mode(context)])

    # ------------------------------------------------------------------ dynamics

    def DoCalcTimeDerivatives(self, context, derivatives_out) -> None:
        x = context.get_continuous_state_vector().CopyToVector()
        values = context.get_discrete_state(self._mode_index).get_value()
        mode, switched = values[_MODE], values[_SWITCH_TIME]
        command = np.minimum(np.maximum(self._jet_port.Eval(context), 0.0), self._jets.max_thrust)
        thrust = x[6:10]
        out = np.empty(10)
        out[6:] = (command - thrust) * self._inverse_lag
        a = self._amphibious
        crossing = context.get_time() - switched < a.crossing_time
        if mode == WATER and not crossing:
            current = (self._current_port.Eval(context) if self._current_port.HasValue(context)
                       else None)
            port = self._current_acceleration_port
            acceleration = port.Eval(context) if port.HasValue(context) else None
            eta_dot, nu_dot = derivatives(self._sphere, x[:3], x[3:6], self._B @ thrust, current,
                                          acceleration)
            out[:3] = eta_dot
            out[3:6] = nu_dot
        else:
            limit = a.crossing_speed_fraction * self._land.max_speed if crossing else None
            out[:6] = land_derivatives(self._sphere, self._land, a, x[:6], self._B @ thrust,
                                       limit)
        derivatives_out.SetFromVector(out)


def land_derivatives(sphere: SphereParameters, land: LandParameters,
                     amphibious: AmphibiousParameters, eta_nu: np.ndarray, wrench: np.ndarray,
                     speed_limit: float | None = None) -> np.ndarray:
    """(eta_dot, nu_dot) of the crawling gait with side-slip damping (pure numpy).

    u_dot = (u_cmd - u) / t_u, v_dot = -v / t_v, r_dot = (r_cmd - r) / t_r, with
    (u_cmd, r_cmd) from :func:`systems.land_plant.gait_command`, the surge command
    further clipped to ``speed_limit`` [m/s] when given; eta_dot = R(psi) nu.
    """
    psi, u, v, r = eta_nu[2], eta_nu[3], eta_nu[4], eta_nu[5]
    u_cmd, r_cmd = gait_command(sphere, land, wrench)
    if speed_limit is not None:
        u_cmd = min(max(u_cmd, -speed_limit), speed_limit)
    c, s = math.cos(psi), math.sin(psi)
    return np.array([
        c * u - s * v,
        s * u + c * v,
        r,
        (u_cmd - u) / land.speed_time_constant,
        -v / amphibious.sway_time_constant,
        (r_cmd - r) / land.turn_time_constant,
    ])
