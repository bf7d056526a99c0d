"""WaterCurrent: a constant or slowly varying water current, as a Drake source."""


import dataclasses
import math

from typing import Optional

import numpy as np
from pydrake.systems.framework import LeafSystem

CURRENT_KINDS = ("none", "constant", "sinusoidal")  # built in; the kind is checked by the registry


@dataclasses.dataclass
class CurrentParameters:
    """The water current in the world frame."""

    kind: str = "none"  # none, constant, sinusoidal, or a registered kind (diagrams.registry)
    speed: Optional[float] = None  # mean current speed [m/s]; required by constant, sinusoidal
    direction_deg: float = 0.0  # direction the water flows to, from +x [deg]
    amplitude: float = 0.5  # sinusoidal: relative swing of the speed [-]
    period: float = 20.0  # sinusoidal: period of the swing [s]

    def __post_init__(self) -> None:
        for name in ("speed", "direction_deg", "amplitude", "period"):
            value = getattr(self, name)
            if name == "speed" and value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
                    value):
                raise ValueError(f"current.{name}: expected a finite number, got {value!r}")
        if self.speed is not None and self.speed < 0:
            raise ValueError(f"current.speed: must be >= 0, got {self.speed}")
        if self.period <= 0:
            raise ValueError(f"current.period: must be > 0, got {self.period}")
        if not 0 <= self.amplitude <= 1:
            raise ValueError(f"current.amplitude: must be in [0, 1], got {self.amplitude}")


def current_velocity(p: CurrentParameters, time: float) -> np.ndarray:
    """World-frame current (vx, vy) [m/s] at a time [s]."""
    if p.kind == "none" or not p.speed:
        return np.zeros(2)
    speed = p.speed
    if p.kind == "sinusoidal":
        speed *= 1.0 + p.amplitude * math.sin(2 * math.pi * time / p.period)
    a = math.radians(p.direction_deg)
    return np.array([speed * math.cos(a), speed * math.sin(a)])


def current_acceleration(p: CurrentParameters, time: float) -> np.ndarray:
    """World-frame time derivative of :func:`current_velocity` [m/s^2] at a time [s]."""
    if p.kind != "sinusoidal":
        return np.zeros(2)
    omega = 2 * math.pi / p.period
    rate = p.speed * p.amplitude * omega * math.cos(omega * time)
    a = math.radians(p.direction_deg)
    return np.array([rate * math.cos(a), rate * math.sin(a)])


class WaterCurrent(LeafSystem):
    """Outputs the current velocity of :func:`current_velocity` at the context time, and its
    acceleration (:func:`current_acceleration`), which the water plant needs for the force
    of the accelerating water.

    .. pydrake_system::
        name: WaterCurrent
        output_ports:
        - velocity
        - acceleration
    """

    def __init__(self, parameters: CurrentParameters):
        super().__init__()
        self._p = parameters
        self._velocity_port = self.DeclareVectorOutputPort(
            "velocity", 2, self._calc, prerequisites_of_calc={self.time_ticket()})
        self._acceleration_port = self.DeclareVectorOutputPort(
            "acceleration", 2, self._calc_acceleration,
            prerequisites_of_calc={self.time_ticket()})

    def get_velocity_output_port(self):
        return self._velocity_port

    def get_acceleration_output_port(self):
        return self._acceleration_port

    def _calc(self, context, output) -> None:
        output.SetFromVector(current_velocity(self._p, context.get_time()))

    def _calc_acceleration(self, context, output) -> None:
        output.SetFromVector(current_acceleration(self._p, context.get_time()))
