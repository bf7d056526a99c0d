"""Issue 13 (simulation speed), second independent tester: the restructured systems of
314da00 against their pure references, on hard inputs.

- SymbolicNdiSensor (its sampler is now an AffineSystem, D u + y0) against
  :func:`noisy_pose` / :func:`delivered_sample` and the Python NdiSensor: non-finite
  inputs, signed zeros, odd rates, latencies at 0 and one ulp under the period, start
  times of 3.3 s, 1e6 s and 9.9e11 s, reads at and one ulp around sample and delivery
  times;
- JetAllocator's straight-line fast path against the general ``_allocate`` it was
  written out from: results by their bits and errors by type and message, for odd T_max
  types and hostile wrenches and geometries;
- the inline wrap_angle of guidance's per-tick functions against wrap_angle itself.

The tests named ``test_defect_*`` failed on 314da00 (an AffineSystem sampler, fixed since:
see the SymbolicNdiSensor docstring); the others are regression checks that passed.
"""

import bisect
import math
import struct
from fractions import Fraction

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from systems import guidance
from systems.allocation import JetAllocator, JetParameters, allocation_matrix
from systems.ndi_sensor import NdiParameters, NdiSensor, delivered_sample, noisy_pose
from systems.symbolic_ndi_sensor import SymbolicNdiSensor


def _bits(values):
    """Each float by its IEEE bytes (so -0.0 != 0.0), every NaN alike."""
    return [("nan" if math.isnan(v) else struct.pack("<d", v)) for v in map(float, values)]


class _Table(LeafSystem):
    """A source of rows[k] on [breaks[k], breaks[k + 1]) (rows[0] before breaks[0]):
    exact values, -0.0, inf and NaN included (a PiecewisePolynomial drops the sign of
    a zero)."""

    def __init__(self, breaks, rows):
        super().__init__()
        self._breaks = list(breaks)
        self._rows = [[float(v) for v in row] for row in rows]
        self.DeclareVectorOutputPort("y", len(self._rows[0]), self._calc,
                                     prerequisites_of_calc={self.time_ticket()})

    def _calc(self, context, output):
        k = max(0, bisect.bisect_right(self._breaks, context.get_time()) - 1)
        output.SetFromVector(self._rows[k])


def _read(sensor, state, noise, times, t0=0.0):
    """(pose, valid) of ``sensor`` at each of ``times`` (ascending), fed by the sources
    ``state`` and ``noise``, from the start time t0."""
    builder = DiagramBuilder()
    builder.AddSystem(sensor)
    for name, source in (("state", state), ("noise", noise)):
        builder.AddSystem(source)
        builder.Connect(source.get_output_port(0), sensor.GetInputPort(name))
    if sensor.HasInputPort("dropout_draw"):
        draw = builder.AddSystem(ConstantVectorSource([0.5]))
        builder.Connect(draw.get_output_port(0), sensor.GetInputPort("dropout_draw"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    context.SetTime(t0)
    simulator.Initialize()
    own = sensor.GetMyContextFromRoot(context)
    out = []
    for t in times:
        simulator.AdvanceTo(t)
        out.append((sensor.GetOutputPort("measured_pose").Eval(own).tolist(),
                    sensor.GetOutputPort("measurement_valid").Eval(own)[0]))
    return out


def _sample_rows(p, breaks, states, noises, sample_times):
    """The pure model's buffer: one row [t, noisy x, y, psi, valid] per sample time."""
    def at(rows, t):
        return rows[max(0, bisect.bisect_right(breaks, t) - 1)]

    return np.array([[t, *noisy_pose(p, at(states, t)[:3], at(noises, t)), 1.0]
                     for t in sample_times])


# ------------------------------------------------------------------ DEFECT 1: 0 * inf = NaN

# (Fixed: the sensor now holds the samples as sampled and its delivery computes
# x + sigma n per output, as the single symbolic system of b726d33 did.)


@pytest.mark.parametrize("velocity", [
    (math.nan, 0.0, 0.0), (0.0, math.inf, 0.0), (0.0, 0.0, -math.inf)],
    ids=["u nan", "v inf", "r -inf"])
def test_defect_velocities_the_sensor_never_reads_do_not_spoil_the_measurement(velocity):
    # DEFECT (314da00): the sampler's matrix product multiplies u, v, r by 0, and
    # 0 * inf and 0 * NaN are NaN, so the measured pose AND the valid flag come out NaN
    # (b726d33's symbolic sensor and the Python NdiSensor ignore u, v, r). The pose
    # expected is noisy_pose of the true pose, the flag 1.
    p = NdiParameters()
    state, noise = [1.0, 2.0, 0.3, *velocity], [0.5, -0.2, 0.1]
    expected = noisy_pose(p, state[:3], noise)
    for sensor in (NdiSensor(p), SymbolicNdiSensor(p)):
        (pose, valid), = _read(sensor, ConstantVectorSource(state),
                               ConstantVectorSource(noise), [0.1])
        assert _bits(pose) == _bits(expected), type(sensor).__name__
        assert valid == 1.0, type(sensor).__name__


@pytest.mark.parametrize("bad, p", [
    ("psi nan", NdiParameters()),
    ("x inf", NdiParameters()),
    ("sigma n overflows", NdiParameters(position_rms=1.7e308, heading_rms_deg=0.2)),
], ids=lambda v: v if isinstance(v, str) else "")
def test_defect_one_non_finite_sample_spoils_that_sample_only(bad, p):
    # DEFECT (314da00): one sample with a non-finite pose (or a finite position_rms whose
    # sigma n overflows) makes every later measurement NaN, valid flag included: the held
    # rows feed back through the same product (0 * NaN). The pure model (noisy_pose,
    # delivered_sample) and NdiSensor deliver the next samples normally.
    period = p.period
    breaks = [(k + 1 / 3) * period for k in range(-1, 12)]
    states = [[1.0 + 0.01 * k, 2.0 - 0.01 * k, 0.3, 0.1, 0.0, 0.0] for k in range(len(breaks))]
    noises = [[0.5, -0.2, 0.1] for _ in breaks]
    # piece 2, [4/3, 7/3) periods, holds the sample at t = 2 periods
    if bad == "psi nan":
        states[2][2] = math.nan
    elif bad == "x inf":
        states[2][0] = math.inf
    else:
        noises[2] = [3.0, 0.1, 0.1]  # sigma_xy * 3 > 1.8e308
    samples = [k * period for k in range(10)]
    buffer = _sample_rows(p, breaks, states, noises, samples)
    times = [2 * period + p.latency + 1e-4, 4 * period + p.latency + 1e-4,
             8 * period + p.latency + 1e-4]
    expected = []
    for t in times:
        row = delivered_sample(buffer[buffer[:, 0] <= t], t, p.latency)
        expected.append((row[1:4].tolist(), 1.0))
    assert not all(map(math.isfinite, expected[0][0]))  # the bad sample itself
    for sensor in (NdiSensor(p), SymbolicNdiSensor(p)):
        got = _read(sensor, _Table(breaks, states), _Table(breaks, noises), times)
        for t, (pose, valid), (pose_ref, valid_ref) in zip(times, got, expected):
            assert _bits(pose) == _bits(pose_ref), (type(sensor).__name__, t)
            assert valid == valid_ref, (type(sensor).__name__, t)


# ------------------------------------------------------------ DEFECT 2: signed zeros

_SIGN_OF_ZERO = pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "as at b726d33 (a known limitation, in the SymbolicNdiSensor docstring): Drake's symbolic "
    "sum starts from +0.0 and drops 0 * n, so an exactly zero component may differ from "
    "noisy_pose's in the sign of the zero"))


@pytest.mark.parametrize("p, noise", [
    (NdiParameters(position_rms=0.0, heading_rms_deg=0.0), [-1.0, -0.5, -2.0]),
    pytest.param(NdiParameters(position_rms=0.0, heading_rms_deg=0.0), [1.0, -0.5, 2.0],
                 marks=_SIGN_OF_ZERO),
    pytest.param(NdiParameters(), [-0.0, -0.0, -0.0], marks=_SIGN_OF_ZERO),
], ids=["sigma 0, noise < 0", "sigma 0, mixed noise", "noise -0.0"])
def test_defect_the_sampled_pose_keeps_the_sign_of_zero_as_noisy_pose(p, noise):
    # DEFECT (314da00): the class docstring says each entry is x + sigma n with exact
    # zeros added, "the same bits"; but +0.0 + -0.0 is +0.0, so a pose component -0.0
    # (a start heading of -0.0 deg, say) with a noise-free axis comes out +0.0 where
    # noisy_pose (and NdiSensor) keep -0.0. (The third case also differed at b726d33.)
    state = [-0.0, -0.0, -0.0, 0.0, 0.0, 0.0]
    expected = noisy_pose(p, state[:3], noise)
    for sensor in (NdiSensor(p), SymbolicNdiSensor(p)):
        (pose, valid), = _read(sensor, ConstantVectorSource(state),
                               ConstantVectorSource(noise), [0.1])
        assert _bits(pose) == _bits(expected), type(sensor).__name__
        assert valid == 1.0


# ------------------------------------------------------------ regression checks (passed)

_HARD = [  # (rate [Hz], latency [s], start time [s])
    (60.0, math.nextafter(1 / 60, 0.0), 0.0),
    (59.999, 0.0, 3.3),
    (7.0, 1 / 7 - 1e-9, 1e6),
    (1000.0, 1e-300, 0.25e-3),
    (50.0, 0.015, 9.9e11),
    (13.7, 0.5 / 13.7, 1 / 60),
]


@pytest.mark.parametrize("rate, latency, t0", _HARD)
def test_symbolic_sensor_reads_as_ndi_sensor_around_every_sample_and_delivery(rate, latency,
                                                                             t0):
    # Reads at each nominal sample time, one ulp either side, at sample + latency and one
    # ulp / 1e-9 either side, mid-period; piecewise-constant truth and noise changing a
    # third of a period after each sample. Both sensors use Drake's event times, so they
    # must agree to the bit (valid flags included) from any start time in [0, 1e12] s.
    p = NdiParameters(rate=rate, latency=latency, position_rms=1e-3, heading_rms_deg=0.5)
    period = p.period
    rng = np.random.default_rng(int(rate * 1000))
    breaks = [max(0.0, t0 + (k + 1 / 3) * period) for k in range(-1, 10)]
    breaks = sorted(set(breaks))
    states = rng.standard_normal((len(breaks), 6)).tolist()
    noises = rng.standard_normal((len(breaks), 3)).tolist()
    times = set()
    first = math.ceil(t0 / period)
    for k in range(first, first + 7):
        s = k * period
        for t in (s, math.nextafter(s, -math.inf), math.nextafter(s, math.inf), s + latency,
                  math.nextafter(s + latency, -math.inf), math.nextafter(s + latency, math.inf),
                  s + latency - 1e-9, s + latency + 1e-9, s + period / 2):
            if t >= t0:
                times.add(t)
    times = sorted(times)
    fast = _read(SymbolicNdiSensor(p), _Table(breaks, states), _Table(breaks, noises), times, t0)
    slow = _read(NdiSensor(p), _Table(breaks, states), _Table(breaks, noises), times, t0)
    assert [(_bits(a), b) for a, b in fast] == [(_bits(a), b) for a, b in slow]
    assert sum(b for _, b in fast) > len(times) / 2  # mostly delivered samples


def test_symbolic_sensor_follows_the_pure_model_at_delivery_boundaries():
    # The pure functions directly: samples at k period from t = 0, each noisy_pose of the
    # truth at that time, delivered by delivered_sample; reads one ulp around t_s + latency.
    p = NdiParameters(rate=59.999, latency=math.nextafter(1 / 59.999, 0.0),
                      position_rms=2e-3, heading_rms_deg=1.0)
    period = p.period
    rng = np.random.default_rng(59)
    breaks = [(k + 1 / 3) * period for k in range(-1, 14)]
    states = (rng.standard_normal((len(breaks), 6)) * 10.0 ** rng.uniform(-3, 3, (len(breaks), 1))
              ).tolist()
    noises = rng.standard_normal((len(breaks), 3)).tolist()
    samples = [k * period for k in range(13)]
    buffer = _sample_rows(p, breaks, states, noises, samples)
    times = sorted({t for s in samples[:11] for t in (
        math.nextafter(s + p.latency, -math.inf), s + p.latency,
        math.nextafter(s + p.latency, math.inf), s + p.latency + 2e-9)})
    got = _read(SymbolicNdiSensor(p), _Table(breaks, states), _Table(breaks, noises), times)
    for t, (pose, valid) in zip(times, got):
        row = delivered_sample(buffer[buffer[:, 0] <= t], t, p.latency)
        assert row is not None
        assert _bits(pose) == _bits(row[1:4]), t
        assert valid == 1.0


# ------------------------------------------------------------ allocator fast path

def _outcome(call, wrench, max_thrust):
    try:
        return ["ok", [(type(v).__name__, repr(v), _bits([v])) for v in call(wrench, max_thrust)]]
    except Exception as error:  # noqa: BLE001 (compared by type and message)
        return ["error", type(error).__name__, str(error)]


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # float16 T_max, 1.7e308 requests
def test_allocator_fast_path_gives_the_general_codes_bits_and_errors_for_odd_inputs():
    rng = np.random.default_rng(13)
    geometries = [allocation_matrix(JetParameters(toe_angle_deg=t)) for t in (0.001, 89.999)]
    geometries += [allocation_matrix(JetParameters(
        position_angles_deg=sorted(rng.uniform(0, 360, 4).tolist()),
        toe_angle_deg=float(rng.uniform(1, 89)), radius=float(rng.uniform(0.05, 0.5))))
        for _ in range(4)]
    geometries += [rng.normal(size=(3, 4)) * 10.0 ** e for e in (-150, 0, 150)]
    max_thrusts = [0.5, 0.3, 5e-324, 1e308, 2, True, np.float32(0.3), np.float16(0.5),
                   Fraction(1, 3), math.nan, math.inf, 0.0, -0.0, -1.0, None, "0.5", 10**400]
    fast_paths = 0
    for B in geometries:
        allocator = JetAllocator(B)
        fast_paths += allocator._every_jet_moves_mu
        caps = (allocator._force_cap, allocator._moment_cap)
        yaw = (allocator._yaw_up, allocator._yaw_down)
        wrenches = [(rng.standard_normal(3) * 10.0 ** rng.uniform(-320, 300)).tolist()
                    for _ in range(25)]
        wrenches += [(B @ rng.choice([0.0, 0.5, 1.0], 4)).tolist() for _ in range(10)]
        wrenches += [[0.0, 0.0, math.nextafter(v, d)] for v in yaw for d in (0.0, 2 * v)]
        wrenches += [[c, -0.0, -c] for c in caps] + [[math.nextafter(c, 2 * c), 0.0, 0.0]
                                                    for c in caps]
        wrenches += [[-0.0, -0.0, -0.0], [5e-324, -5e-324, 0.0], [1.7e308, -1.7e308, 1.7e308],
                     [math.nan, 0.0, 0.0], [0.0, 0.0, math.inf], [1, 2, "3"], [1, 2, "x"],
                     [True, False, 1], np.float32([0.1, -0.2, 0.05]), [10**400, 0, 0],
                     [1j, 0, 0], [0.1, 0.2]]
        for max_thrust in max_thrusts:
            for wrench in wrenches:
                assert (_outcome(allocator.allocate_floats, wrench, max_thrust)
                        == _outcome(allocator._allocate, wrench, max_thrust)), (B, wrench,
                                                                                max_thrust)
    assert fast_paths == len(geometries)  # every one of these moves mu with every jet


# ------------------------------------------------------------ guidance: inline wrap_angle

def test_inline_wrap_angle_of_the_per_tick_functions_is_wrap_angle():
    wrap, pi = guidance.wrap_angle, math.pi
    specials = [pi, -pi, math.nextafter(pi, 4.0), math.nextafter(-pi, -4.0), 0.0, -0.0,
                5e-324, -5e-324, 2 * pi, 3 * pi, 1e300, -1e16, math.inf, math.nan, 1.0]
    rng = np.random.default_rng(3)

    def pick():
        if rng.random() < 0.5:
            return float(rng.choice(specials))
        return float(rng.normal() * 10.0 ** rng.uniform(-5, 3))

    for _ in range(3000):
        est, meas = [pick() for _ in range(6)], [pick() for _ in range(3)]
        x, y, psi, vx, vy, vpsi = est
        px, py, ppsi = x + 0.02 * vx, y + 0.02 * vy, psi + 0.02 * vpsi
        ex, ey, epsi = meas[0] - px, meas[1] - py, wrap(meas[2] - ppsi)
        fraction = 0.1 * 0.02 / 0.02  # (alpha_beta_step's gain, as it computes it)
        gain = (guidance._BETA_GAP_LIMIT if guidance._BETA_GAP_LIMIT < fraction
                else fraction) / 0.02
        expected = (px + 0.5 * ex, py + 0.5 * ey, wrap(ppsi + 0.5 * epsi), vx + gain * ex,
                    vy + gain * ey, vpsi + gain * epsi)
        assert _bits(guidance.alpha_beta_step(est, meas, True, 0.02, 0.5, 0.1)) == _bits(expected)
        assert _bits(guidance.alpha_beta_step(est, meas, False, 0.02, 0.5, 0.1)) == _bits(
            (px, py, wrap(ppsi), vx, vy, vpsi))

        force, psi = (pick(), pick()), pick()
        if math.hypot(*force) >= 0.02:
            forward = math.atan2(force[1], force[0])
            backward = wrap(forward + pi)
            expected = forward if abs(wrap(forward - psi)) <= abs(wrap(backward - psi)) \
                else backward
            assert _bits([guidance.heading_for_force(force, psi, 0.02)]) == _bits([expected])

        route, position = [(pick(), pick()) for _ in range(2)], (pick(), pick())

        def reference(route, index, position, lookahead):
            _, e, _, alpha = guidance.segment_frame(route[index - 1], route[index], position)
            return wrap(alpha + math.atan2(-e, lookahead)), e

        assert _result(guidance.los_course, route, 1, position, 0.12) == _result(
            reference, route, 1, position, 0.12)


def _result(function, *args):
    try:
        return _bits(function(*args))
    except Exception as error:  # noqa: BLE001 (compared by type and message)
        return [type(error).__name__, str(error)]
