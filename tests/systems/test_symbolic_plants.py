"""The symbolic plants against their pure-function references and the Python plants."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput, Sine

from systems.allocation import JetParameters
from systems.hydrodynamics import SphereParameters
from systems.land_plant import LandParameters, LandPlant
from systems.symbolic_land_plant import SymbolicLandPlant
from systems.symbolic_land_plant import reference_derivatives as land_reference
from systems.symbolic_water_plant import SymbolicWaterPlant
from systems.symbolic_water_plant import reference_derivatives as water_reference
from systems.water_plant import WaterPlant

P, J, L = SphereParameters(), JetParameters(), LandParameters()
POSE = (0.4, 3.6, 0.3)


def set_state(plant, context, x):
    plant.GetMutableSubsystemContext(plant.dynamics_system(), context).SetContinuousState(
        np.asarray(x) - np.concatenate([POSE, np.zeros(len(x) - 3)]))


@pytest.mark.parametrize("kind", ["water", "land"])
def test_derivatives_match_the_pure_functions(kind):
    rng = np.random.default_rng(7)
    if kind == "water":
        plant, n = SymbolicWaterPlant(P, J, POSE), 10
        reference = lambda x, cmd, cur, acc: water_reference(P, J, x, cmd, cur, acc)  # noqa: E731
    else:
        plant, n = SymbolicLandPlant(P, J, L, POSE), 5
        reference = lambda x, cmd, cur, acc: land_reference(P, J, L, x, cmd)  # noqa: E731
    context = plant.CreateDefaultContext()
    for _ in range(200):
        x = rng.normal(size=n) * 0.3
        x[2] = rng.uniform(-4, 4)
        command = rng.uniform(-0.2, 0.7, size=4)  # also outside [0, T_max]: clipped
        current = rng.normal(size=2) * 0.05
        acceleration = rng.normal(size=2) * 0.02
        set_state(plant, context, x)
        plant.get_jet_thrusts_input_port().FixValue(context, command)
        plant.get_current_input_port().FixValue(context, current)
        plant.get_current_acceleration_input_port().FixValue(context, acceleration)
        xdot = plant.EvalTimeDerivatives(context).CopyToVector()
        assert xdot == pytest.approx(reference(x, command, current, acceleration), rel=1e-12,
                                     abs=1e-14)
        state = plant.get_state_output_port().Eval(context)
        expected = x[:6] if kind == "water" else [x[0], x[1], x[2], x[3], 0.0, x[4]]
        assert state == pytest.approx(expected, abs=1e-15)
        assert plant.get_pose_output_port().Eval(context) == pytest.approx(x[:3], abs=1e-15)


def test_a_hand_computed_water_derivative():
    # At rest facing +x with jets 2 and 3 spun up to 0.3 N: X = 2 * 0.3 * cos(toe), so
    # u_dot = X / (m + a); the jets hold (command = thrust).
    plant = SymbolicWaterPlant(P, J)
    context = plant.CreateDefaultContext()
    set_state(plant, context, np.concatenate([POSE[:2], [0.0], np.zeros(3),
                                              [0.0, 0.3, 0.3, 0.0]]))
    plant.get_jet_thrusts_input_port().FixValue(context, [0.0, 0.3, 0.3, 0.0])
    plant.get_current_input_port().FixValue(context, [0.0, 0.0])
    plant.get_current_acceleration_input_port().FixValue(context, [0.0, 0.0])
    xdot = plant.EvalTimeDerivatives(context).CopyToVector()
    surge = 2 * 0.3 * math.cos(math.radians(J.toe_angle_deg))
    assert xdot[3] == pytest.approx(surge / (P.mass + P.added_mass), rel=1e-12)
    assert xdot[[0, 1, 2, 4, 5]] == pytest.approx([0.0] * 5, abs=1e-15)
    assert xdot[6:] == pytest.approx([0.0] * 4, abs=1e-15)


@pytest.mark.parametrize("kind", ["water", "land"])
def test_ports_and_default_pose(kind):
    plant = SymbolicWaterPlant(P, J, POSE) if kind == "water" else SymbolicLandPlant(
        P, J, L, POSE)
    assert plant.get_jet_thrusts_input_port().get_name() == "jet_thrusts"
    assert plant.get_jet_thrusts_input_port().size() == 4
    assert plant.get_current_input_port().get_name() == "current"
    assert plant.get_current_input_port().size() == 2
    assert plant.get_current_acceleration_input_port().get_name() == "current_acceleration"
    assert plant.get_current_acceleration_input_port().size() == 2
    assert plant.get_state_output_port().get_name() == "state"
    assert plant.get_state_output_port().size() == 6
    assert plant.get_pose_output_port().size() == 3
    context = plant.CreateDefaultContext()
    assert plant.get_mode_output_port().Eval(context)[0] == (1.0 if kind == "water" else 0.0)  # starts at its initial pose, like the Python plants
    assert plant.get_pose_output_port().Eval(context) == pytest.approx(POSE)
    plant.set_pose(context, (1.0, 2.0, -0.5))
    assert plant.get_state_output_port().Eval(context) == pytest.approx(
        [1.0, 2.0, -0.5, 0.0, 0.0, 0.0])


def open_loop(plant, duration=8.0):
    """The plant under time-varying thrust commands in a current; its state log."""
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    wave = builder.AddSystem(Sine(np.array([0.2, 0.3, 0.25, 0.1]), np.array([1.0, 2.0, 0.5, 3.0]),
                                  np.zeros(4)))
    offset = builder.AddSystem(ConstantVectorSource([0.25, 0.3, 0.2, 0.3]))
    add = builder.AddSystem(Adder(2, 4))
    builder.Connect(wave.get_output_port(0), add.get_input_port(0))
    builder.Connect(offset.get_output_port(0), add.get_input_port(1))
    builder.Connect(add.get_output_port(), plant.get_jet_thrusts_input_port())
    # An accelerating current: velocity 0.02 sin(0.7 t) +-, acceleration its derivative.
    current = builder.AddSystem(Sine(np.array([0.02, -0.01]), np.array([0.7, 0.7]), np.zeros(2)))
    builder.Connect(current.get_output_port(0), plant.get_current_input_port())
    builder.Connect(current.get_output_port(1), plant.get_current_acceleration_input_port())
    log = LogVectorOutput(plant.get_state_output_port(), builder, 0.1)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    return log.FindLog(simulator.get_context()).data()


def test_trajectories_equal_the_python_plants():
    water = open_loop(WaterPlant(P, J, POSE)), open_loop(SymbolicWaterPlant(P, J, POSE))
    assert np.max(np.abs(water[0] - water[1])) < 1e-12
    assert np.max(np.abs(water[0][:2, -1] - np.array(POSE[:2]))) > 0.05  # it moved
    land = open_loop(LandPlant(P, J, L, POSE)), open_loop(SymbolicLandPlant(P, J, L, POSE))
    assert np.max(np.abs(land[0] - land[1])) < 1e-12
    assert np.max(np.abs(land[0][:2, -1] - np.array(POSE[:2]))) > 0.02  # it moved (and turned)


@pytest.mark.parametrize("kind", ["water", "land"])
def test_the_still_water_variant_has_no_current_ports_and_the_same_derivatives(kind):
    # current=False builds the equations with a zero current (fewer operations for Drake):
    # every derivative and output equals the full plant's with zero current inputs, bit
    # for bit, and the plant has no current ports to leave unconnected.
    if kind == "water":
        full, still, n = SymbolicWaterPlant(P, J, POSE), SymbolicWaterPlant(P, J, POSE, False), 10
    else:
        full, still, n = (SymbolicLandPlant(P, J, L, POSE), SymbolicLandPlant(P, J, L, POSE, False),
                          5)
    assert not still.HasInputPort("current") and not still.HasInputPort("current_acceleration")
    assert still.num_input_ports() == 1 and full.num_input_ports() == 3
    rng = np.random.default_rng(11)
    a, b = full.CreateDefaultContext(), still.CreateDefaultContext()
    full.get_current_input_port().FixValue(a, np.zeros(2))
    full.get_current_acceleration_input_port().FixValue(a, np.zeros(2))
    for _ in range(200):
        x = rng.normal(size=n) * 0.3
        x[2] = rng.uniform(-4, 4)
        command = rng.uniform(-0.2, 0.7, size=4)
        for plant, context in ((full, a), (still, b)):
            set_state(plant, context, x)
            plant.get_jet_thrusts_input_port().FixValue(context, command)
        assert np.array_equal(full.EvalTimeDerivatives(a).CopyToVector(),
                              still.EvalTimeDerivatives(b).CopyToVector())
        for name in ("state", "pose", "mode"):
            assert np.array_equal(full.GetOutputPort(name).Eval(a),
                                  still.GetOutputPort(name).Eval(b))
