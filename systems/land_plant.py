"""LandPlant: the amphibious sphere crawling on its four legs (the paper's experiment, Sec. V)."""


import dataclasses
import math

import numpy as np

from systems.allocation import JetParameters, allocation_matrix
from systems.hydrodynamics import SphereParameters, terminal_speed, terminal_yaw_rate
from systems.plant_base import PlanarPlant


@dataclasses.dataclass
class LandParameters:
    """Gait limits and response of the crawling robot. All values are estimates."""

    max_speed: float = 0.08  # crawling speed limit [m/s]
    max_turn_rate: float = 0.6  # turn-rate limit [rad/s]
    speed_time_constant: float = 0.3  # first-order response of the gait speed [s]
    turn_time_constant: float = 0.2  # first-order response of the turn rate [s]

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"plant.land.{f.name}: must be a finite number > 0, got {value!r}")


def gait_command(sphere: SphereParameters, land: LandParameters, wrench: np.ndarray):
    """Map a jet wrench (X, Y, N) to gait commands (u_cmd, r_cmd).

    The crawler walks at the speed and turns at the rate that the same wrench
    would give the sphere in steady state in water (its terminal speed and yaw
    rate), clipped to the gait limits; the sway force Y is ignored (the legs do
    not side-step). So the water controller, which feeds forward the water
    drag, commands the intended speed on land too.
    """
    u_cmd = terminal_speed(sphere, float(wrench[0]))
    r_cmd = terminal_yaw_rate(sphere, float(wrench[2]))
    return (float(np.clip(u_cmd, -land.max_speed, land.max_speed)),
            float(np.clip(r_cmd, -land.max_turn_rate, land.max_turn_rate)))


class LandPlant(PlanarPlant):
    """Kinematic crawling model with speed and turn-rate limits and a first-order response.

    Continuous state (5): (x, y, psi) [m, m, rad], surge speed u [m/s], turn rate r
    [rad/s]. x_dot = u cos psi, y_dot = u sin psi, psi_dot = r,
    u_dot = (u_cmd - u) / t_u, r_dot = (r_cmd - r) / t_r, with (u_cmd, r_cmd) from
    :func:`gait_command` of the commanded jet wrench. It has the water plant's
    ports, so a scenario swaps one for the other without touching the controller.

    The land plant ignores the water current: its ``current`` and
    ``current_acceleration`` inputs are accepted (so the ports match) and unused.
    A scenario that sets a current on land gets one warning
    (:func:`diagrams.simulation.MakeSimulationDiagram`).

    .. pydrake_system::
        name: LandPlant
        input_ports:
        - jet_thrusts
        - current (optional, ignored)
        - current_acceleration (optional, ignored)
        output_ports:
        - state
        - pose
        - mode

    ``state`` (6) is (x, y, psi, u, v = 0, r); ``pose`` (3) is (x, y, psi); ``mode`` (1) is
    always 0 (land).
    """

    MODE = 0.0  # land

    def __init__(self, sphere: SphereParameters, jets: JetParameters, land: LandParameters,
                 initial_pose=(0.0, 0.0, 0.0)):
        super().__init__(5, initial_pose)
        self._sphere = sphere
        self._jets = jets
        self._land = land
        self._B = allocation_matrix(jets)

    def state_vector(self, x: np.ndarray) -> np.ndarray:
        return np.array([x[0], x[1], x[2], x[3], 0.0, x[4]])

    def DoCalcTimeDerivatives(self, context, derivatives_out) -> None:
        x = context.get_continuous_state_vector().CopyToVector()
        command = np.clip(self._jet_port.Eval(context), 0.0, self._jets.max_thrust)
        u_cmd, r_cmd = gait_command(self._sphere, self._land, self._B @ command)
        psi, u, r = x[2], x[3], x[4]
        derivatives_out.get_mutable_vector().SetFromVector([
            u * math.cos(psi),
            u * math.sin(psi),
            r,
            (u_cmd - u) / self._land.speed_time_constant,
            (r_cmd - r) / self._land.turn_time_constant,
        ])
