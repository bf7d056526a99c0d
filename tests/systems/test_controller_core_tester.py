"""An independent tester's cases for the WaypointController's C tick (issue 13).

Each defect found by trying to break the claim "the C tick gives the same bits as the
Python code for every state it handles" has its regression test here, built from the case
that showed it. As in tests/systems/test_controller_core.py, the Python code
(``compiled=False``) is the reference.
"""

import math

import numpy as np
import pytest

import systems.waypoint_controller as wc
from systems.allocation import JetParameters
from systems.guidance import ControllerParameters
from tests.systems.test_controller_core import Spy, one_tick

pytestmark = pytest.mark.skipif(wc._controller_core is None,
                                reason="systems._controller_core is not built")


@pytest.fixture
def spy(monkeypatch):
    s = Spy(wc._controller_core)
    monkeypatch.setattr(wc, "_controller_core", s)
    return s


def test_corner_speed_squares_as_python_s_power(spy):
    # desired_speed squares the corner speed with `passing ** 2`: CPython's float power,
    # libm's pow(x, 2.0), which is not always the correctly rounded x * x (glibc's pow is
    # within 0.52 ulp). A C compiler folds pow(x, 2.0) into x * x, so the C tick differed
    # in the last bit of the desired speed, and so of the thrusts, for about 1 corner speed
    # in 1,000. Here: a 90 degree corner at (1, 0), so its speed is cruise * fraction,
    # the robot at rest on the segment just before it (acceptance radius 0), where the
    # braking to the corner sets the desired speed.
    waypoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    cases = differ = 0
    for k in range(550, 850):  # (588 and 799 show it, with these distances)
        fraction = k / 1000
        params = ControllerParameters(min_corner_fraction=fraction, acceptance_radius=0.0,
                                      anticipation_time=0.0)
        passing = params.cruise_speed * fraction
        for x in (1.0 - 2.0**-40, 0.999):
            aim = 1.0 - x
            square = 2.0 * params.braking_deceleration * aim
            # the case can show the defect: the two squares give different corner speeds
            differ += math.sqrt(passing ** 2 + square) != math.sqrt(passing * passing + square)
            memory = [x, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, -1.0]
            args = (params, JetParameters(), waypoints, memory, [x, 0.0, 0.0], 1.0)
            expected = one_tick(*args, compiled=False)
            handled = spy.handled
            assert one_tick(*args) == expected, (fraction, x)
            assert spy.handled == handled + 1  # the C tick handled it
            cases += 1
    assert differ >= 1, "no case where pow(x, 2) and x * x differ: the test cannot fail"
