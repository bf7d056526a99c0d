"""The sphere's hydrodynamics and the WaterPlant system, against hand-computed values."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from systems.allocation import JetParameters, allocation_matrix
from systems.hydrodynamics import (
    SphereParameters,
    derivatives,
    derivatives_matrix_form,
    terminal_speed,
)
from systems.water_plant import WaterPlant

P = SphereParameters()


def test_sphere_added_mass_and_drag_by_hand():
    volume = 4 / 3 * math.pi * 0.14**3  # 0.0114940 m^3
    assert P.added_mass == pytest.approx(0.5 * 1000 * volume)
    assert P.added_mass == pytest.approx(5.747, abs=1e-3)
    assert P.quadratic_damping == pytest.approx(0.5 * 1000 * 0.47 * math.pi * 0.14**2)


def test_scalar_and_matrix_forms_agree():
    rng = np.random.default_rng(0)
    for _ in range(20):
        eta, nu, tau = rng.normal(size=3), rng.normal(size=3) * 0.2, rng.normal(size=3)
        current = rng.normal(size=2) * 0.1
        a = derivatives(P, eta, nu, tau, current)
        b = derivatives_matrix_form(P, eta, nu, tau, current)
        assert np.allclose(a[0], b[0]) and np.allclose(a[1], b[1])


def test_at_rest_acceleration_is_force_over_total_mass():
    _, nu_dot = derivatives(P, np.zeros(3), np.zeros(3), np.array([1.0, -0.5, 0.2]))
    m = P.mass + P.added_mass
    assert nu_dot == pytest.approx([1.0 / m, -0.5 / m, 0.2 / P.yaw_inertia])


def make_plant():
    jets = JetParameters(toe_angle_deg=15.0)  # the hand computations use 15 deg
    plant = WaterPlant(P, jets)
    return plant, jets, plant.CreateDefaultContext()


def test_ports():
    plant, _, _ = make_plant()
    assert plant.get_jet_thrusts_input_port().get_name() == "jet_thrusts"
    assert plant.get_jet_thrusts_input_port().size() == 4
    assert plant.get_current_input_port().size() == 2
    assert plant.get_state_output_port().get_name() == "state"
    assert plant.get_state_output_port().size() == 6
    assert plant.get_pose_output_port().size() == 3


def test_time_derivatives_with_fixed_thrust():
    plant, jets, context = make_plant()
    thrust = np.array([0.0, 0.3, 0.3, 0.0])
    plant.get_jet_thrusts_input_port().FixValue(context, thrust)
    x = np.zeros(10)
    x[2] = 0.5  # heading
    x[6:] = thrust  # jets already spun up
    context.SetContinuousState(x)
    xdot = plant.EvalTimeDerivatives(context).CopyToVector()
    # Jets 2 and 3 push at +-15 deg: X = 2 * 0.3 * cos 15 deg, Y = 0, N = 0.
    surge = 2 * 0.3 * math.cos(math.radians(15))
    assert xdot[3:6] == pytest.approx([surge / (P.mass + P.added_mass), 0.0, 0.0], abs=1e-12)
    assert xdot[:3] == pytest.approx([0.0, 0.0, 0.0])
    assert xdot[6:] == pytest.approx([0.0] * 4)


def test_jet_spin_up_lag():
    plant, jets, context = make_plant()
    plant.get_jet_thrusts_input_port().FixValue(context, [0.4, 0.0, 1.0, 0.0])
    xdot = plant.EvalTimeDerivatives(context).CopyToVector()
    # (clip(T_cmd, 0, 0.5) - 0) / 0.1 s
    assert xdot[6:] == pytest.approx([4.0, 0.0, 5.0, 0.0])


def simulate(thrust, duration, current=None):
    plant, jets, context = make_plant()
    plant.get_jet_thrusts_input_port().FixValue(context, thrust)
    if current is not None:
        plant.get_current_input_port().FixValue(context, current)
    simulator = Simulator(plant, context)
    simulator.AdvanceTo(duration)
    return context.get_continuous_state_vector().CopyToVector()


def test_constant_thrust_reaches_the_analytic_terminal_speed():
    thrust = 0.2
    x = simulate([0.0, thrust, thrust, 0.0], 120.0)
    force = 2 * thrust * math.cos(math.radians(15))
    # Solve d_q U^2 + d_l U = F by hand.
    dq, dl = P.quadratic_damping, P.linear_damping
    expected = (-dl + math.sqrt(dl**2 + 4 * dq * force)) / (2 * dq)
    assert terminal_speed(P, force) == pytest.approx(expected)
    assert x[3] == pytest.approx(expected, rel=1e-4)
    assert x[4] == pytest.approx(0.0, abs=1e-9) and x[1] == pytest.approx(0.0, abs=1e-9)


def test_pure_yaw_moment_gives_no_translation():
    # Jets 1 and 3 push in opposite directions: equal thrust is a pure moment.
    x = simulate([0.3, 0.0, 0.3, 0.0], 10.0)
    assert abs(x[5]) > 0.1  # it turns
    assert x[:2] == pytest.approx([0.0, 0.0], abs=1e-12)
    assert x[3:5] == pytest.approx([0.0, 0.0], abs=1e-12)


def test_idle_sphere_drifts_with_the_current():
    x = simulate([0.0] * 4, 200.0, current=[0.05, 0.0])
    assert x[3] == pytest.approx(0.05, rel=1e-3)  # no relative flow: no drag
    assert x[4] == pytest.approx(0.0, abs=1e-9)


def test_top_speed_is_of_the_papers_class():
    jets = JetParameters()
    force = 2 * jets.max_thrust * math.cos(math.radians(jets.toe_angle_deg))
    assert 0.15 < terminal_speed(P, force) < 0.3


def test_bad_parameters_name_the_field():
    with pytest.raises(ValueError, match="plant.radius"):
        SphereParameters(radius=0.0)
    with pytest.raises(ValueError, match="plant.drag_coefficient"):
        SphereParameters(drag_coefficient=-1.0)
    assert allocation_matrix(JetParameters()).shape == (3, 4)


# --- The accelerating current (issue 8): (rho V + a) dU_c/dt. ---

def test_accelerating_water_force_by_hand():
    # At rest in still-moving water (nu = nu_c = 0 at this instant), with the water
    # accelerating at 0.01 m/s^2 along +x and the hull turned by 90 deg: the force is
    # (rho V + a) * 0.01 along world +x, body -y.
    accel = np.array([0.01, 0.0])
    _, nu_dot = derivatives(P, np.array([0.0, 0.0, math.pi / 2]), np.zeros(3), np.zeros(3),
                            np.zeros(2), accel)
    force = (1000 * 4 / 3 * math.pi * 0.14**3 + P.added_mass) * 0.01
    assert nu_dot == pytest.approx([0.0, -force / (P.mass + P.added_mass), 0.0], abs=1e-15)
    b = derivatives_matrix_form(P, np.array([0.0, 0.0, math.pi / 2]), np.zeros(3), np.zeros(3),
                                np.zeros(2), accel)
    assert np.allclose(b[1], nu_dot, atol=1e-15)


#: A neutral sphere (m = rho V) with (almost) no drag: in an accelerating current
#: M nu_dot = (rho V + a) dU_c/dt = M dU_c/dt, so starting with the water it keeps the
#: water's velocity.
NEUTRAL_SPHERE = SphereParameters(mass=1000 * 4 / 3 * math.pi * 0.14**3, drag_coefficient=0.0,
                                  linear_damping=1e-12)


def worst_slip_in_an_oscillating_current(plant, connect_acceleration=True, before=None):
    """Largest |nu - U_c| [m/s] over 16 s of a plant (jets off, heading 0, starting with
    the water) in a sinusoidal current whose acceleration reaches its
    ``current_acceleration`` port only if ``connect_acceleration`` (else it reads zero).
    ``before(plant_context)`` runs before the simulation. Returns (worst, plant_context)."""
    from pydrake.systems.framework import DiagramBuilder

    from systems.water_current import CurrentParameters, WaterCurrent, current_velocity

    flow = CurrentParameters(kind="sinusoidal", speed=0.05, direction_deg=30.0, amplitude=0.8,
                             period=8.0)
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    current = builder.AddSystem(WaterCurrent(flow))
    builder.Connect(current.get_velocity_output_port(), plant.get_current_input_port())
    if connect_acceleration:
        builder.Connect(current.get_acceleration_output_port(),
                        plant.get_current_acceleration_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    plant.get_jet_thrusts_input_port().FixValue(plant_context, np.zeros(4))
    if not connect_acceleration:
        plant.get_current_acceleration_input_port().FixValue(plant_context, np.zeros(2))
    if before is not None:
        before(plant_context)
    x = np.zeros(10)
    x[3:5] = current_velocity(flow, 0.0)  # heading 0: body = world
    plant_context.SetContinuousState(x)
    worst = 0.0
    for t in np.arange(0.5, 16.0 + 1e-9, 0.5):
        simulator.AdvanceTo(t)
        nu = plant_context.get_continuous_state_vector().CopyToVector()[3:5]
        worst = max(worst, float(np.linalg.norm(nu - current_velocity(flow, t))))
    return worst, plant_context


def test_free_neutral_sphere_moves_with_an_oscillating_current():
    # Relative velocity 0 (see NEUTRAL_SPHERE); the swing is 0.08 m/s peak to peak.
    worst, _ = worst_slip_in_an_oscillating_current(WaterPlant(NEUTRAL_SPHERE, JetParameters()))
    assert worst < 1e-6


def test_the_precomputed_surge_drag_is_linear_plus_quadratic_drag():
    from systems.hydrodynamics import surge_drag, surge_drag_function

    p = SphereParameters()
    drag = surge_drag_function(p)
    quadratic = 0.5 * p.water_density * p.drag_coefficient * math.pi * p.radius ** 2  # by hand
    for speed in np.concatenate([np.linspace(-0.5, 0.5, 101), [0.0, -0.0, 1e-300, 7.0]]):
        u = float(speed)
        expected = (p.linear_damping + quadratic * abs(u)) * u
        assert drag(u) == pytest.approx(expected, rel=1e-15, abs=1e-300)
        assert surge_drag(p, u) == drag(u)
