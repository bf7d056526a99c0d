"""Water-jet thruster geometry and allocation (pure numpy, no Drake).

Four non-reversing jets sit at 90 deg spacing around the hull, at body angles
theta_i = 45, 135, 225, 315 deg and radius r_j. Each pushes the hull along a
fixed body direction alpha_i. By default the two rear jets (135, 225 deg) push
forward and the two front jets (45, 315 deg) push backward, each splayed
outward by ``toe_angle`` (which gives sway authority and lengthens the yaw
lever arm to r_j sin(135 deg - toe)); jets on opposite corners have opposite
moments:

    alpha = (180 - toe, +toe, -toe, 180 + toe)   for theta = (45, 135, 225, 315) deg

A jet i with thrust T_i >= 0 gives the body wrench T_i b_i,
b_i = (cos alpha_i, sin alpha_i, p_i x d_i) (Fossen 2021, Sec. 11.2.1, eq. 11.3),
so tau = B T with B = [b_1 .. b_4] (3 x 4).

Allocation. With this geometry the columns of B sum to zero: (1, 1, 1, 1) spans
the null space, so any wrench is reachable with non-negative thrusts (the jets
"positively span" the plane). The allocator takes the least-norm solution
T0 = B^+ tau and adds the smallest multiple of (1, 1, 1, 1) that makes every
thrust non-negative: of all non-negative exact solutions this has the least
norm. When the largest thrust then exceeds T_max, the whole vector is scaled
down. Saturation keeps the turn: when the full wrench does not fit, the yaw
moment is allocated first (scaled down if even it does not fit) and the
translation (X, Y) is added with the largest factor in [0, 1] that keeps every
jet within [0, T_max].
For a general geometry (columns not summing to zero) the same rule is applied
with a projected-gradient non-negative least squares fallback.
"""


import dataclasses
import math

import numpy as np


@dataclasses.dataclass
class JetParameters:
    """Geometry and limits of the four water jets. Values are estimates for the paper's class."""

    position_angles_deg: list[float] = dataclasses.field(
        default_factory=lambda: [45.0, 135.0, 225.0, 315.0]
    )  # body angle theta_i of each jet around the hull [deg]
    radius: float = 0.12  # distance r_j of the jets from the centre [m]; estimate
    toe_angle_deg: float = 15.0  # outward splay of the jet directions [deg]; estimate
    max_thrust: float = 0.5  # T_max of one jet [N]; estimate, gives ~0.23 m/s top speed
    time_constant: float = 0.1  # first-order spin-up lag of a jet [s]; estimate

    def __post_init__(self) -> None:
        if len(self.position_angles_deg) != 4:
            raise ValueError(
                f"jets.position_angles_deg: expected 4 angles, got {len(self.position_angles_deg)}"
            )
        for name in ("radius", "max_thrust", "time_constant"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not value > 0 or not math.isfinite(value):
                raise ValueError(f"jets.{name}: must be a finite number > 0, got {value!r}")
        if not 0 < self.toe_angle_deg < 90:
            raise ValueError(f"jets.toe_angle_deg: must be in (0, 90), got {self.toe_angle_deg}")

    def directions_deg(self) -> list[float]:
        """Body direction alpha_i of each jet's thrust [deg]."""
        t = self.toe_angle_deg
        return [180.0 - t, t, -t, 180.0 + t]


def allocation_matrix(p: JetParameters) -> np.ndarray:
    """B (3 x 4): column i is the wrench (X, Y, N) of jet i at unit thrust [-, -, m]."""
    B = np.zeros((3, 4))
    for i, (theta, alpha) in enumerate(zip(p.position_angles_deg, p.directions_deg())):
        th, al = math.radians(theta), math.radians(alpha)
        px, py = p.radius * math.cos(th), p.radius * math.sin(th)
        dx, dy = math.cos(al), math.sin(al)
        B[:, i] = [dx, dy, px * dy - py * dx]
    return B


class JetAllocator:
    """Allocation for a fixed matrix B, with its pseudo-inverse computed once.

    The per-call arithmetic is on Python floats: with 3 x 4 matrices that is
    several times faster than numpy's per-call overhead, and the controller
    calls it at 50 Hz.
    """

    def __init__(self, B: np.ndarray):
        self.B = np.asarray(B, dtype=float)
        self._pinv = [tuple(map(float, row)) for row in np.linalg.pinv(self.B)]
        self._spanning = bool(np.allclose(self.B @ np.ones(self.B.shape[1]), 0.0, atol=1e-12))

    def least_norm_nonnegative(self, wrench) -> list[float]:
        """The least-norm non-negative T with B T = wrench (exact when the jets positively span)."""
        w0, w1, w2 = float(wrench[0]), float(wrench[1]), float(wrench[2])
        t0 = [a * w0 + b * w1 + c * w2 for a, b, c in self._pinv]
        if self._spanning:
            low = min(t0)
            return [t - low for t in t0] if low < 0 else t0
        return list(_nonnegative_least_squares(self.B, np.array([w0, w1, w2]), np.array(t0)))

    def allocate(self, wrench, max_thrust: float) -> np.ndarray:
        """Non-negative jet thrusts T (4) with B T = wrench when feasible, within [0, max_thrust].

        See the module docstring for the rule.
        """
        return np.array(self.allocate_list(wrench, max_thrust))

    def allocate_list(self, wrench, max_thrust: float) -> list[float]:
        """:meth:`allocate` as a list of floats (no numpy, for the controller's tick)."""
        thrusts = self.least_norm_nonnegative(wrench)
        if max(thrusts) > max_thrust:
            turn = self.least_norm_nonnegative((0.0, 0.0, wrench[2]))
            peak = max(turn)
            if peak > max_thrust:
                thrusts = [t * (max_thrust / peak) for t in turn]
            else:
                surge = self.least_norm_nonnegative((wrench[0], wrench[1], 0.0))
                ratios = [(max_thrust - a) / b for a, b in zip(turn, surge) if b > 1e-15]
                scale = min(1.0, min(ratios)) if ratios else 0.0
                thrusts = [a + scale * b for a, b in zip(turn, surge)]
        return [min(max(t, 0.0), max_thrust) for t in thrusts]


def _nonnegative_least_squares(B: np.ndarray, w: np.ndarray, start: np.ndarray) -> np.ndarray:
    x = np.maximum(start, 0.0)
    step = 1.0 / max(np.linalg.norm(B, 2) ** 2, 1e-12)
    for _ in range(500):
        x = np.maximum(x - step * (B.T @ (B @ x - w)), 0.0)
    return x
