"""An independent tester's cases for the WaypointController's C tick (issue 13).

Each defect found by trying to break the claim "the C tick gives the same bits as the
Python code for every state it handles" has its regression test here, built from the case
that showed it. As in tests/systems/test_controller_core.py, the Python code
(``compiled=False``) is the reference.
"""

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

import systems.waypoint_controller as wc
from systems.allocation import JetParameters
from systems.guidance import ControllerParameters
from tests.systems.test_controller_core import Spy, one_tick

needs_core = pytest.mark.skipif(wc._controller_core is None,
                                reason="systems._controller_core is not built")


@pytest.fixture
def spy(monkeypatch):
    s = Spy(wc._controller_core)
    monkeypatch.setattr(wc, "_controller_core", s)
    return s


@needs_core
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


@needs_core
@pytest.mark.parametrize("field, value", [("force_deadband", 2**60 + 1),
                                          ("max_dead_reckoning", 2**53 + 3)])
def test_int_parameters_are_compared_as_python_compares_them(spy, field, value):
    # ControllerParameters takes ints. Python compares an int with a float exactly
    # (2.0**60 < 2**60 + 1), the C tick compared their doubles (2**60 + 1 rounds to 2**60).
    # Deadband: the force is exactly 2**60 N (velocity error 2**60 m/s with K_V = 1), below
    # the deadband for Python (the heading is held) but not for the C tick. Dead
    # reckoning: 2**53 + 4 s without a sample is past the limit 2**53 + 3 (a hold) for
    # Python, not for the C tick (2**53 + 3 rounds to 2**53 + 4).
    assert float(value) != value  # the int has no exact double
    params = ControllerParameters(**{field: value, "velocity_kp": 1.0})
    waypoints = [[0.0, 0.0], [1.0, 0.0]]
    if field == "force_deadband":
        memory = [0.0, 0.0, 1.0, -2.0**60, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, -1.0]
    else:
        memory = [0.2, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 2.0**53 + 4, 1.0, 0.0, 0.0, -1.0]
    args = (params, JetParameters(), waypoints, memory, [0.0, 0.0, 0.0], 0.0)
    assert one_tick(*args) == one_tick(*args, compiled=False)


@needs_core
def test_jets_changed_after_construction_are_used_as_the_python_code_uses_them(spy):
    # The controller (and the plants) read jets.max_thrust each tick; the C tick held the
    # value it had when the controller was built. A sweep that edits the shared
    # JetParameters between runs got the old thrust limit in C, the new one in Python.
    from pydrake.common.value import Value

    from systems.hydrodynamics import SphereParameters
    from systems.waypoint_controller import WaypointController

    results = []
    for compiled in (True, False):
        jets = JetParameters()
        controller = WaypointController(ControllerParameters(), SphereParameters(), jets,
                                        compiled=compiled)
        jets.max_thrust = 0.125  # after construction
        context = controller.CreateDefaultContext()
        controller.get_waypoints_input_port().FixValue(
            context, Value(np.array([[0.0, 0.0], [1.0, 0.0]])))
        controller.get_measured_pose_input_port().FixValue(context, [0.0, 0.5, 0.0])
        controller.get_measurement_valid_input_port().FixValue(context, [1.0])
        context.get_mutable_discrete_state(0).SetFromVector(
            [0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, -1.0])
        thrusts = controller.EvalUniquePeriodicDiscreteUpdate(context).get_value(2)
        results.append(np.asarray(thrusts).tobytes())
        assert max(thrusts) <= 0.125  # the new limit (saturated: 0.5 m off track)
    assert results[0] == results[1]


def _pair(params, jets, waypoints):
    """Two controllers (Python, C) with their contexts, the waypoints fixed."""
    from pydrake.common.value import Value

    from systems.hydrodynamics import SphereParameters
    from systems.waypoint_controller import WaypointController

    pair = []
    for compiled in (False, True):
        controller = WaypointController(params, SphereParameters(), jets, compiled=compiled)
        context = controller.CreateDefaultContext()
        controller.get_waypoints_input_port().FixValue(context, Value(np.asarray(waypoints,
                                                                                  float)))
        pair.append((controller, context))
    return pair


def _tick(pair, memory, measured, valid):
    out = []
    for controller, context in pair:
        controller.get_measured_pose_input_port().FixValue(context, list(measured))
        controller.get_measurement_valid_input_port().FixValue(context, [valid])
        context.get_mutable_discrete_state(0).SetFromVector(np.asarray(memory, float))
        try:
            values = controller.EvalUniquePeriodicDiscreteUpdate(context)
            out.append([np.asarray(values.get_value(i)).tobytes()
                        for i in range(values.num_groups())])
        except Exception as e:  # noqa: BLE001 (the same failure is the expected result)
            out.append(type(e))
    return out


@needs_core
def test_exact_boundaries_give_the_same_bits(spy):
    # Each threshold of the tick met exactly (binary fractions, so that the distances and
    # speeds are exact): the distance to the goal at goal_tolerance, the speed at
    # stop_speed, the force at the deadband, the time without a sample at
    # max_dead_reckoning, valid at 0.5; headings at +-pi and multiples of 2 pi, signed
    # zeros everywhere, indices fractional, negative and far out of range; repeated,
    # zero-length and reversing segments; forces and moments that saturate the jets.
    pi = math.pi
    params = ControllerParameters(goal_tolerance=2.0**-7, stop_speed=2.0**-6,
                                  force_deadband=2.0**-5, velocity_kp=8.0,
                                  max_dead_reckoning=0.5, period=2.0**-6)
    dt = params.period
    paths = [[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 1.0]],  # repeated goal
             [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]],  # reversal
             [[-0.0, -0.0], [-0.0, -0.0], [1.0, -0.0]],  # zero-length first segment
             [[0.0, 0.0], [1.0, 0.0]]]
    compared = 0
    for waypoints in paths:
        pair = _pair(params, JetParameters(), waypoints)
        gx, gy = waypoints[-1]
        n = len(waypoints)
        positions = [(gx - 2.0**-7, gy), (gx, gy - 2.0**-7), (gx - 2.0**-8, gy), (gx, gy),
                     (-0.0, -0.0), (0.5, 0.0), (0.5, -0.0), (0.5, 0.25), (1.0, 0.0)]
        velocities = [(2.0**-6, 0.0), (0.0, -2.0**-6), (2.0**-8, -0.0), (-0.0, -0.0),
                      (-2.0**-8, 0.0), (0.5, 0.5), (-3.0, 2.0)]
        headings = [pi, -pi, 2 * pi, -2 * pi, -0.0, math.nextafter(pi, 0.0),
                    math.nextafter(-pi, 0.0), 3 * pi]
        indices = [1.0, 1.9999999, -3.0, -0.0, 0.9999999, 2.5, 1e14, -1e14, n - 1.0, n + 5.0]
        losts = [0.0, -0.0, params.max_dead_reckoning, params.max_dead_reckoning - dt, dt]
        cases = []
        for (x, y), (vx, vy) in itertools.product(positions, velocities):
            cases.append((x, y, 0.0, vx, vy, 0.0, 0.0, 1.0))
        for psi, r in itertools.product(headings, [0.0, -0.0, 40.0, -40.0]):
            cases.append((0.5, 0.25, psi, 0.05, 0.0, r, 0.0, 1.0))
        for index, lost, valid in itertools.product(indices, losts, [1.0, 0.5, 0.0]):
            cases.append((0.5, 0.0, 0.0, 2.0**-6, 0.0, 0.0, lost, valid, index))
        for x, y, psi, vx, vy, r, lost, valid, *index in cases:
            index = index[0] if index else 1.0
            # (x, y) is where the estimate predicts the robot (exactly: binary fractions),
            # and measured there too (a zero residual: the speed stays exact)
            memory = [x - dt * vx, y - dt * vy, psi, vx, vy, r, 1.0, lost, index, -0.0, -0.0,
                      -1.0]
            assert (memory[0] + dt * vx, memory[1] + dt * vy) == (x, y)
            measured = [x, y, psi + dt * r]
            python, compiled = _tick(pair, memory, measured, valid)
            assert compiled == python, (waypoints, memory, valid)
            compared += 1
    assert spy.handled > 0.5 * compared, (spy.handled, compared)


def test_the_compiler_looked_for_is_the_one_pip_install_uses(monkeypatch):
    # setuptools compiles with $CC when it is set: `CC=/nonexistent/cc pip install -e .`
    # installs without the extension, and test_the_extension_is_built then looked for
    # Python's own compiler (gcc, found) and failed, saying a compiler is here.
    from tests.systems.test_controller_core import c_compiler

    monkeypatch.setenv("CC", "/nonexistent/cc -pthread")
    assert c_compiler() == "/nonexistent/cc"
    monkeypatch.delenv("CC")
    assert c_compiler() != "/nonexistent/cc"


ROOT = Path(__file__).resolve().parents[2]
SOURCE = ROOT / "systems" / "_controller_core.c"


@needs_core
def test_the_built_extension_is_not_older_than_its_source():
    # pip install -e . compiles the extension once, into systems/. A merge or pull that
    # changes the C file left the old build in place: `make test` reinstalled only when
    # pyproject.toml changed, and the tests then ran the old C code.
    built = Path(wc._controller_core.__file__)
    if built.parent != SOURCE.parent:
        pytest.skip(f"the extension is not built in place ({built})")
    assert built.stat().st_mtime >= SOURCE.stat().st_mtime, (
        f"{built.name} is older than {SOURCE.name}: rebuild it (make venv, or "
        f".venv/bin/python -m pip install -e .)")


def test_make_rebuilds_the_extension_when_its_source_changes():
    rule = next(line for line in (ROOT / "Makefile").read_text().splitlines()
                if line.startswith("$(BIN)/.installed:"))
    assert "systems/_controller_core.c" in rule.split(":", 1)[1].split()
