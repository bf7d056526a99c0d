import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from systems.allocation import JetParameters, allocation_matrix
from systems.hydrodynamics import SphereParameters, terminal_speed
from systems.land_plant import LandParameters, LandPlant, gait_command


def test_gait_command_is_the_water_terminal_speed_clipped():
    sphere, land = SphereParameters(), LandParameters()
    u, r = gait_command(sphere, land, np.array([0.05, 0.3, 0.0]))
    assert u == pytest.approx(terminal_speed(sphere, 0.05))
    assert r == 0.0  # the sway force is ignored
    u, r = gait_command(sphere, land, np.array([5.0, 0.0, -5.0]))
    assert u == land.max_speed and r == -land.max_turn_rate


def test_crawls_straight_at_the_commanded_speed():
    sphere, jets, land = SphereParameters(), JetParameters(), LandParameters()
    plant = LandPlant(sphere, jets, land, initial_pose=(0.5, 0.5, math.pi / 2))
    assert plant.get_state_output_port().size() == 6
    context = plant.CreateDefaultContext()
    thrust = [0.0, 0.02, 0.02, 0.0]  # X = 0.04 cos 15 deg
    plant.get_jet_thrusts_input_port().FixValue(context, thrust)
    Simulator(plant, context).AdvanceTo(10.0)
    x = context.get_continuous_state_vector().CopyToVector()
    expected = terminal_speed(sphere, float((allocation_matrix(jets) @ thrust)[0]))
    assert expected < land.max_speed
    assert x[3] == pytest.approx(expected, rel=1e-6)  # after 33 time constants
    assert x[0] == pytest.approx(0.5, abs=1e-12)  # heading +y: no x motion
    # Distance: the lag costs u * t_u of travel: y = 0.5 + u (10 - 0.3 (1 - e^{-10/0.3})).
    assert x[1] == pytest.approx(0.5 + expected * (10 - 0.3), rel=1e-4)
