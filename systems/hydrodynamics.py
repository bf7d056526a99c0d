"""Planar (3-DOF) hydrodynamics of the amphibious sphere, in Fossen's notation.

Pure numpy, no Drake: the WaterPlant system is a thin shell around these.

    eta = (x, y, psi)  pose in the world (x, y horizontal, z up; psi counter-clockwise
                       from x) [m, m, rad]
    nu  = (u, v, r)    body-frame surge, sway velocity and yaw rate [m/s, m/s, rad/s]
    tau = (X, Y, N)    body-frame forces and yaw moment [N, N, N m]

    eta_dot = R(psi) nu                                   (Fossen 2021, eq. 2.40, 3-DOF)
    M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r = tau        (Fossen 2021, eq. 6.1 / 10.138)
    M = M_RB + M_A

with nu_r = nu - nu_c the velocity relative to an irrotational, uniform water
current nu_c (Fossen 2021, Sec. 10.3), plus the force of the water's own
acceleration. In the body frame nu_c_dot = (r v_c, -r u_c, 0) + R^T dU_c/dt for a
world-frame current U_c(t). A uniform accelerating flow pushes the sphere with
(rho V + a) dU_c/dt: the Froude-Krylov force rho V dU_c/dt (the pressure gradient
that accelerates the water) plus the added-mass reaction a dU_c/dt (Newman 1977,
Marine Hydrodynamics, Sec. 4.13; Morison's inertia coefficient C_M = 1 + C_a = 1.5
for a sphere). So

    M nu_dot = tau - C_RB(nu) nu - C_A(nu_r) nu_r - D(nu_r) nu_r
               + M_A (r v_c, -r u_c, 0) + (rho V + a) R^T (dU_c/dt, 0)

and a free, neutrally buoyant sphere (m = rho V) moves with the water.

- M_RB = diag(m, m, I_z), centre of gravity at the centre (x_g = 0), I_z = 2/5 m R^2
  (solid sphere; estimate).
- M_A = diag(a, a, 0) with a = 0.5 rho V, the added mass of a sphere (Newman 1977,
  Marine Hydrodynamics, Sec. 4.11); a sphere has no rotational added mass.
- C_RB(nu) = [[0, 0, -m v], [0, 0, m u], [m v, -m u, 0]] (Fossen 2021, eq. 6.43, x_g = 0).
- C_A(nu_r) = [[0, 0, -a v_r], [0, 0, a u_r], [a v_r, -a u_r, 0]] (Fossen 2021, eq. 6.50);
  with equal surge and sway added mass the Munk moment cancels.
- D(nu_r) nu_r = (d_l + d_q |U_r|) (u_r, v_r) for translation, with the quadratic
  term the sphere's drag 0.5 rho C_d A |U_r| (Hoerner 1965, C_d = 0.47 for a sphere at
  subcritical Reynolds number), and (d_r + d_rr |r|) r in yaw.
"""


import dataclasses
import math

import numpy as np

WATER_DENSITY = 1000.0  # [kg/m^3], fresh water


@dataclasses.dataclass
class SphereParameters:
    """Physical parameters of the amphibious sphere in water.

    The defaults describe a robot of the paper's class (Sec. II: a spherical
    amphibious robot with a hemispherical acrylic shell and four water-jet legs).
    Values marked "estimate" are ours, not measured.
    """

    radius: float = 0.14  # hull radius R [m]; estimate (0.28 m diameter, paper's class)
    mass: float = 11.5  # rigid-body mass m [kg]; estimate: neutrally buoyant, rho (4/3) pi R^3
    yaw_inertia: float = 0.09  # I_z [kg m^2]; estimate: solid sphere 2/5 m R^2
    water_density: float = WATER_DENSITY  # rho [kg/m^3]; fresh water
    drag_coefficient: float = 0.47  # C_d [-]; sphere, subcritical Re (Hoerner 1965)
    linear_damping: float = 1.0  # d_l [N s/m]; estimate: legs and jet intakes at low speed
    yaw_linear_damping: float = 0.05  # d_r [N m s/rad]; estimate
    yaw_quadratic_damping: float = 0.02  # d_rr [N m s^2/rad^2]; estimate

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"plant.{f.name}: expected a finite number, got {value!r}")
        for name in ("radius", "mass", "yaw_inertia", "water_density"):
            if getattr(self, name) <= 0:
                raise ValueError(f"plant.{name}: must be > 0, got {getattr(self, name)}")
        for name in ("drag_coefficient", "linear_damping", "yaw_linear_damping",
                     "yaw_quadratic_damping"):
            if getattr(self, name) < 0:
                raise ValueError(f"plant.{name}: must be >= 0, got {getattr(self, name)}")
        if self.linear_damping == 0 and self.drag_coefficient == 0:
            raise ValueError("plant: needs some translational damping")
        if self.yaw_linear_damping == 0 and self.yaw_quadratic_damping == 0:
            raise ValueError("plant: needs some yaw damping")

    @property
    def volume(self) -> float:
        """Displaced volume V = 4/3 pi R^3 [m^3]."""
        return 4.0 / 3.0 * math.pi * self.radius**3

    @property
    def added_mass(self) -> float:
        """Surge and sway added mass a = 0.5 rho V [kg] (sphere)."""
        return 0.5 * self.water_density * self.volume

    @property
    def quadratic_damping(self) -> float:
        """d_q = 0.5 rho C_d A with A = pi R^2 [kg/m]."""
        return 0.5 * self.water_density * self.drag_coefficient * math.pi * self.radius**2


def rotation(psi: float) -> np.ndarray:
    """R(psi): body to world rotation of the 3-DOF pose (Fossen 2021, eq. 2.40)."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def mass_matrix(p: SphereParameters) -> np.ndarray:
    """M = M_RB + M_A [kg, kg, kg m^2]."""
    a = p.added_mass
    return np.diag([p.mass + a, p.mass + a, p.yaw_inertia])


def coriolis_rigid_body(p: SphereParameters, nu: np.ndarray) -> np.ndarray:
    """C_RB(nu) for x_g = 0 (Fossen 2021, eq. 6.43)."""
    u, v, _ = nu
    m = p.mass
    return np.array([[0.0, 0.0, -m * v], [0.0, 0.0, m * u], [m * v, -m * u, 0.0]])


def coriolis_added_mass(p: SphereParameters, nu_r: np.ndarray) -> np.ndarray:
    """C_A(nu_r) for diagonal added mass diag(a, a, 0) (Fossen 2021, eq. 6.50)."""
    u, v, _ = nu_r
    a = p.added_mass
    return np.array([[0.0, 0.0, -a * v], [0.0, 0.0, a * u], [a * v, -a * u, 0.0]])


def damping_force(p: SphereParameters, nu_r: np.ndarray) -> np.ndarray:
    """D(nu_r) nu_r: linear plus quadratic drag [N, N, N m]."""
    u, v, r = nu_r
    speed = math.hypot(u, v)
    k = p.linear_damping + p.quadratic_damping * speed
    return np.array([k * u, k * v, (p.yaw_linear_damping + p.yaw_quadratic_damping * abs(r)) * r])


def terminal_speed(p: SphereParameters, force: float) -> float:
    """Steady speed [m/s] at which the drag balances a constant force [N] (d_q U^2 + d_l U = F)."""
    f = abs(force)
    dq, dl = p.quadratic_damping, p.linear_damping
    if dq == 0:
        return math.copysign(f / dl, force)
    return math.copysign((-dl + math.sqrt(dl * dl + 4 * dq * f)) / (2 * dq), force)


def terminal_yaw_rate(p: SphereParameters, moment: float) -> float:
    """Steady yaw rate [rad/s] at which the yaw damping balances a constant moment [N m]."""
    n = abs(moment)
    dq, dl = p.yaw_quadratic_damping, p.yaw_linear_damping
    if dq == 0:
        return math.copysign(n / dl, moment)
    return math.copysign((-dl + math.sqrt(dl * dl + 4 * dq * n)) / (2 * dq), moment)


def surge_drag(p: SphereParameters, speed: float) -> float:
    """Drag force [N] at a straight-line speed [m/s]: the surge feed-forward of the controller."""
    return surge_drag_function(p)(speed)


def surge_drag_function(p: SphereParameters):
    """:func:`surge_drag` for one sphere, its coefficients computed once: speed [m/s] ->
    drag [N] = (d_l + d_q |u|) u (the controller calls it every tick)."""
    linear, quadratic = p.linear_damping, p.quadratic_damping

    def drag(speed: float) -> float:
        return (linear + quadratic * abs(speed)) * speed

    return drag


def derivatives(
    p: SphereParameters,
    eta: np.ndarray,
    nu: np.ndarray,
    tau: np.ndarray,
    current_world: np.ndarray | None = None,
    current_acceleration_world: np.ndarray | None = None,
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """(eta_dot, nu_dot) of the sphere under body wrench tau and a world-frame current.

    Args:
        current_world: the current's velocity (vx, vy) [m/s]; None for still water.
        current_acceleration_world: its time derivative [m/s^2]; None for a steady current.

    Written out in scalars (M is diagonal) because the simulator calls it often;
    ``tests/systems/test_hydrodynamics.py`` checks it against the matrix form of
    the module docstring.
    """
    psi = float(eta[2])
    u, v, r = float(nu[0]), float(nu[1]), float(nu[2])
    c, s = math.cos(psi), math.sin(psi)
    if current_world is None:
        uc = vc = 0.0
    else:
        cx, cy = float(current_world[0]), float(current_world[1])
        uc, vc = c * cx + s * cy, -s * cx + c * cy
    if current_acceleration_world is None:
        fx = fy = 0.0
    else:
        ax, ay = float(current_acceleration_world[0]), float(current_acceleration_world[1])
        inertia = p.water_density * p.volume + p.added_mass  # rho V + a [kg]
        fx, fy = inertia * (c * ax + s * ay), inertia * (-s * ax + c * ay)
    ur, vr = u - uc, v - vc
    m, a = p.mass, p.added_mass
    k = p.linear_damping + p.quadratic_damping * math.hypot(ur, vr)
    # C_RB(nu) nu = (-m v r, m u r, 0); C_A(nu_r) nu_r = (-a v_r r, a u_r r, 0);
    # M_A (r v_c, -r u_c, 0); (fx, fy) = (rho V + a) R^T dU_c/dt.
    x_dot = (float(tau[0]) + m * v * r + a * vr * r - k * ur + a * r * vc + fx) / (m + a)
    y_dot = (float(tau[1]) - m * u * r - a * ur * r - k * vr - a * r * uc + fy) / (m + a)
    r_dot = (float(tau[2]) - (p.yaw_linear_damping + p.yaw_quadratic_damping * abs(r)) * r) / (
        p.yaw_inertia
    )
    return (c * u - s * v, s * u + c * v, r), (x_dot, y_dot, r_dot)


def derivatives_matrix_form(
    p: SphereParameters,
    eta: np.ndarray,
    nu: np.ndarray,
    tau: np.ndarray,
    current_world: np.ndarray | None = None,
    current_acceleration_world: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The same as :func:`derivatives`, in Fossen's matrix form (slower; the reference)."""
    R = rotation(float(eta[2]))
    nu = np.asarray(nu, dtype=float)
    if current_world is None:
        nu_c = np.zeros(3)
    else:
        nu_c = R.T @ np.array([current_world[0], current_world[1], 0.0])
    if current_acceleration_world is None:
        water_acceleration = np.zeros(3)
    else:
        water_acceleration = R.T @ np.array([*current_acceleration_world[:2], 0.0])
    nu_r = nu - nu_c
    r = nu[2]
    turning = np.array([r * nu_c[1], -r * nu_c[0], 0.0])  # body rate of a steady current
    M_A = np.diag([p.added_mass, p.added_mass, 0.0])
    froude_krylov = p.water_density * p.volume * np.diag([1.0, 1.0, 0.0])
    rhs = (
        np.asarray(tau, dtype=float)
        - coriolis_rigid_body(p, nu) @ nu
        - coriolis_added_mass(p, nu_r) @ nu_r
        - damping_force(p, nu_r)
        + M_A @ (turning + water_acceleration)
        + froude_krylov @ water_acceleration
    )
    return R @ nu, np.linalg.solve(mass_matrix(p), rhs)
