"""The WaypointController's tick in C (systems/_controller_core.c) against its Python code.

The C tick must give the same bits as the Python code for every state it handles, and
hand every other state back (None) untouched. Each case below runs one tick in two
controllers, compiled and ``compiled=False``, from the same state and inputs, and compares
the new discrete state bit for bit (and the exception, where the Python code raises).
"""

import math
import os
import shutil
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.value import Value

import systems.waypoint_controller as wc
from systems.allocation import JetParameters
from systems.guidance import ControllerParameters
from systems.hydrodynamics import SphereParameters
from systems.waypoint_controller import WaypointController

ROOT = Path(__file__).resolve().parents[2]


def c_compiler() -> str:
    """The C compiler pip install uses: $CC when set (setuptools takes it), else Python's."""
    return (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").split()[0]


def test_the_extension_is_built():
    # pip install -e . builds it. It is optional: without a C compiler the install goes on
    # and every tick runs in Python (the same results, slower). With a compiler on this
    # machine (CI has one), a missing extension is a build defect.
    compiler = c_compiler()
    if wc._controller_core is None and shutil.which(compiler) is None:
        pytest.skip(f"no C compiler ({compiler!r}): the controller runs in Python only")
    assert wc._controller_core is not None, (
        "systems._controller_core is not built although a C compiler is here: reinstall "
        "(pip install -e .) and read its build output")


pytestmark_core = pytest.mark.skipif(wc._controller_core is None,
                                     reason="systems._controller_core is not built")


class Spy:
    """Counts the C ticks that were handled (not None)."""

    def __init__(self, core):
        self.core, self.handled, self.declined = core, 0, 0

    def __getattr__(self, name):
        return getattr(self.core, name)

    def step(self, *args):
        result = self.core.step(*args)
        if result is None:
            self.declined += 1
        else:
            self.handled += 1
        return result


@pytest.fixture
def spy(monkeypatch):
    s = Spy(wc._controller_core)
    monkeypatch.setattr(wc, "_controller_core", s)
    return s


def bits(values) -> list[bytes]:
    return [np.asarray(values.get_value(i), dtype=float).tobytes()
            for i in range(values.num_groups())]


def one_tick(params, jets, waypoints, memory, measured, valid, flags=None, compiled=True,
             mode=None, land_speed_limit=None):
    """(the discrete state after one tick as bytes per group, or the exception's type)."""
    controller = WaypointController(params, SphereParameters(), jets, compiled=compiled,
                                    land_speed_limit=land_speed_limit)
    context = controller.CreateDefaultContext()
    controller.get_waypoints_input_port().FixValue(context, Value(np.asarray(waypoints, float)))
    if flags is not None:
        controller.get_target_flags_input_port().FixValue(context, Value(np.asarray(flags, bool)))
    if mode is not None:
        controller.get_mode_input_port().FixValue(context, [mode])
    controller.get_measured_pose_input_port().FixValue(context, list(measured))
    controller.get_measurement_valid_input_port().FixValue(context, [valid])
    context.get_mutable_discrete_state(0).SetFromVector(np.asarray(memory, float))
    try:
        return bits(controller.EvalUniquePeriodicDiscreteUpdate(context))
    except Exception as e:  # noqa: BLE001 (the same failure is the expected result)
        return type(e)


def random_case(rng: np.random.Generator):
    """A hostile tick: scales from 1e-6 to 1e6 m, zero-length and reversing segments,
    headings at +-pi, saturating forces, dead reckoning, out-of-range indices."""
    scale = 10.0 ** rng.choice([-6, -3, -1, 0, 0, 0, 1, 3, 6])
    n = int(rng.integers(2, 9))
    waypoints = np.cumsum(rng.normal(size=(n, 2)), axis=0) * scale
    if n > 2 and rng.random() < 0.3:  # a zero-length segment
        k = int(rng.integers(1, n))
        waypoints[k] = waypoints[k - 1]
    if n > 2 and rng.random() < 0.2:  # a reversal
        k = int(rng.integers(1, n - 1))
        waypoints[k + 1] = waypoints[k - 1]
    k = int(rng.integers(0, n))
    near = rng.random() < 0.2  # at a waypoint (the goal, often)
    position = waypoints[k] + rng.normal(size=2) * scale * (1e-4 if near else 0.3)
    if rng.random() < 0.1:
        position = waypoints[-1] + rng.normal(size=2) * 1e-3  # within goal tolerance
    psi = float(rng.choice([math.pi, -math.pi, 0.0, rng.uniform(-4, 4), rng.uniform(-4, 4)]))
    speed_scale = float(rng.choice([0.0, 1e-3, 0.05, 0.1, 1.0, 50.0]))
    velocity = rng.normal(size=2) * speed_scale
    r = float(rng.normal() * rng.choice([0.0, 0.1, 3.0]))
    lost = float(rng.choice([0.0, 0.0, 0.02, 0.5, 0.98, 1.0, 1.02, 5.0]))
    index = float(rng.choice([0, 1, 1, 2, n - 1, n, n + 3, rng.integers(0, n)]))
    started = float(rng.choice([1.0, 1.0, 1.0, 0.0]))
    memory = [position[0], position[1], psi, velocity[0], velocity[1], r, started, lost,
              index, 0.0, 0.0, -1.0]
    measured = [position[0] + rng.normal() * 1e-4 * scale, position[1] + rng.normal() * 1e-4,
                psi + float(rng.choice([0.0, 1e-3, 6.3, -6.3]))]
    valid = float(rng.choice([1.0, 1.0, 0.0]))
    params = ControllerParameters(
        cruise_speed=float(rng.choice([0.1, 0.1, 0.03, 2.0])),
        lookahead=float(rng.choice([0.12, 0.12, 1e-4, 10.0])),
        force_deadband=float(rng.choice([0.02, 0.0, 5.0])),
        velocity_kp=float(rng.choice([10.0, 10.0, 0.0, 1e3])),
        min_corner_fraction=float(rng.choice([0.25, 0.0, 1.0])))
    jets = JetParameters(max_thrust=float(rng.choice([0.5, 0.5, 0.3, 7.0])))
    return params, jets, waypoints, memory, measured, valid


@pytestmark_core
def test_random_hostile_ticks_give_the_same_bits(spy):
    rng = np.random.default_rng(20261215)
    for case in range(600):
        args = random_case(rng)
        expected = one_tick(*args, compiled=False)
        before = spy.handled
        got = one_tick(*args, compiled=True)
        assert got == expected, (case, args, spy.handled > before)
    # The comparison exercised the C tick (not only its refusals).
    assert spy.handled > 250, (spy.handled, spy.declined)
    assert spy.declined > 50, (spy.handled, spy.declined)


@pytestmark_core
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 1e308])
@pytest.mark.parametrize("where", ["memory", "measured", "valid"])
def test_non_finite_inputs_are_the_python_code_s(spy, bad, where):
    params, jets = ControllerParameters(), JetParameters()
    waypoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    memory = [0.2, 0.01, 0.1, 0.05, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, -1.0]
    measured, valid = [0.2, 0.01, 0.1], 1.0
    if where == "memory":
        memory[3] = bad
    elif where == "measured":
        measured[1] = bad
    else:
        valid = bad
    expected = one_tick(params, jets, waypoints, memory, measured, valid, compiled=False)
    assert one_tick(params, jets, waypoints, memory, measured, valid) == expected
    if not math.isfinite(bad):
        assert spy.handled == 0  # handed to the Python code


@pytestmark_core
def test_states_outside_the_common_case_are_the_python_code_s(spy):
    params, jets = ControllerParameters(dwell_time=1.0), JetParameters()
    waypoints = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    base = [0.2, 0.01, 0.1, 0.05, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, -1.0]
    cases = {
        "not started": dict(memory={6: 0.0}),
        "restart after a hold": dict(memory={7: 1.5}),
        "hold": dict(memory={7: 0.99}, valid=0.0),
        "reached": dict(memory={9: 1.0}),
        "dwelling": dict(memory={11: 0.3}),
        "a mission": dict(flags=[False, True, False]),
    }
    for name, case in cases.items():
        memory = list(base)
        for k, v in case.get("memory", {}).items():
            memory[k] = v
        valid = case.get("valid", 1.0)
        flags = case.get("flags")
        handled = spy.handled
        expected = one_tick(params, jets, waypoints, memory, [0.2, 0.01, 0.1], valid, flags,
                            compiled=False)
        got = one_tick(params, jets, waypoints, memory, [0.2, 0.01, 0.1], valid, flags)
        assert got == expected, name
        assert spy.handled == handled, name


@pytestmark_core
@pytest.mark.parametrize("mode", [0.0, 1.0])
def test_hybrid_plant_modes_use_their_own_speeds(spy, mode):
    # Amphibious: the mode input picks the land or water parameters each tick.
    params, jets = ControllerParameters(cruise_speed=0.3), JetParameters()
    waypoints = [[0.0, 0.0], [5.0, 0.0]]
    memory = [0.2, 0.01, 0.1, 0.05, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, -1.0]
    args = (params, jets, waypoints, memory, [0.2, 0.01, 0.1], 1.0)
    expected = one_tick(*args, compiled=False, mode=mode, land_speed_limit=0.05)
    assert one_tick(*args, mode=mode, land_speed_limit=0.05) == expected
    assert spy.handled == 1
    other = one_tick(*args, compiled=False, mode=1.0 - mode, land_speed_limit=0.05)
    assert other != expected  # the modes differ (else the test would not see a mix-up)


def run_logs(name: str, duration: float, compiled: bool, monkeypatch):
    from diagrams import simulation
    from diagrams.scenario import load_scenario

    monkeypatch.setattr(wc, "_controller_core", wc._controller_core if compiled else None)
    scenario, folder = load_scenario(ROOT / "scenarios" / f"{name}.yaml",
                                     f"simulation_duration: {duration}")
    result = simulation.run(scenario=scenario, base_dir=folder, graphviz=False)
    return result.trajectory.tobytes(), result.summary


@pytestmark_core
@pytest.mark.parametrize("name, duration", [("paper-textbook-water", 12.0),
                                            ("amphibious-beach", 12.0), ("ndi-dropouts", 12.0),
                                            ("water-current", 8.0), ("paper-experiment-land", 8.0),
                                            ("paper-multitarget-water", 6.0)])
def test_closed_loop_logs_are_the_same_bits(name, duration, monkeypatch):
    core = wc._controller_core
    spy = Spy(core)
    monkeypatch.setattr(wc, "_controller_core", spy)
    compiled, summary = run_logs(name, duration, True, monkeypatch)
    handled = spy.handled
    monkeypatch.setattr(wc, "_controller_core", core)
    python, reference = run_logs(name, duration, False, monkeypatch)
    assert compiled == python
    timing = ("wall", "cpu", "real_time")  # the run's own speed, not its results
    assert {k: v for k, v in summary.items() if not any(t in k for t in timing)} == \
        {k: v for k, v in reference.items() if not any(t in k for t in timing)}
    if name == "paper-textbook-water":
        assert handled >= 0.95 * duration * 50  # nearly every tick in C


@pytestmark_core
def test_the_route_survives_a_context_clone():
    controller = WaypointController(ControllerParameters(), SphereParameters(), JetParameters())
    context = controller.CreateDefaultContext()
    controller.get_waypoints_input_port().FixValue(context, Value(np.array([[0.0, 0.0],
                                                                          [1.0, 0.0]])))
    controller.get_measured_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    controller.get_measurement_valid_input_port().FixValue(context, [1.0])
    first = controller.EvalUniquePeriodicDiscreteUpdate(context)
    context.SetDiscreteState(first)
    clone = context.Clone()
    a = bits(controller.EvalUniquePeriodicDiscreteUpdate(context))
    assert bits(controller.EvalUniquePeriodicDiscreteUpdate(clone)) == a


def test_compiled_false_runs_python_only(monkeypatch):
    spy = Spy(wc._controller_core)
    monkeypatch.setattr(wc, "_controller_core", spy)
    controller = WaypointController(ControllerParameters(), SphereParameters(), JetParameters(),
                                    compiled=False)
    context = controller.CreateDefaultContext()
    controller.get_waypoints_input_port().FixValue(context, Value(np.array([[0.0, 0.0],
                                                                          [1.0, 0.0]])))
    controller.get_measured_pose_input_port().FixValue(context, [0.0, 0.0, 0.0])
    controller.get_measurement_valid_input_port().FixValue(context, [1.0])
    for _ in range(3):
        context.SetDiscreteState(controller.EvalUniquePeriodicDiscreteUpdate(context))
    assert spy.handled == spy.declined == 0
