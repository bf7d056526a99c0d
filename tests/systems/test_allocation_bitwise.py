"""allocate_floats against the general code it was written out from, bit for bit.

Where every jet moves mu, ``JetAllocator.allocate_floats`` (and ``allocate``) run a
straight-line copy of ``JetAllocator._allocate`` (issue 13: simulation speed). The copy must
give the very floats the general code gives, signed zeros and float types included, for every
input: requests that fit and saturated ones, pure yaw, zero and negative-zero wrenches, tiny
and huge ones, several T_max types, and geometries whose null direction has components of
either sign, one near 0.
"""

import itertools
import math
import pickle
import struct

import numpy as np
import pytest

from systems.allocation import JetAllocator, JetParameters, allocation_matrix


def _near_degenerate(eps):
    """Three unit jets and a fourth pushing (1, 1, eps): the null direction is
    (1, 1, eps, -1) / sqrt(3 + eps^2), so jet 3 moves mu by ~eps only (and jet 4 by a
    negative amount)."""
    return np.array([[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, eps]])


_JETS = [
    JetParameters(),
    JetParameters(toe_angle_deg=5.0, max_thrust=1.7),
    JetParameters(toe_angle_deg=85.0),
    JetParameters(position_angles_deg=[10.0, 100.0, 200.0, 300.0], toe_angle_deg=40.0,
                  radius=0.3, max_thrust=3.0),
    JetParameters(position_angles_deg=[0.0, 90.0, 180.0, 300.0], toe_angle_deg=60.0),
    JetParameters(radius=50.0, max_thrust=1e-3),
    # jet 3 almost on jet 1, pushing the other way: null components of -2.9e-11
    JetParameters(position_angles_deg=[45.0, 135.0, 45.00000001, 315.0], toe_angle_deg=20.0),
]
#: (B, T_max of its jets, does every jet move mu)
_GEOMETRIES = [(allocation_matrix(j), j.max_thrust, True) for j in _JETS] + [
    (_near_degenerate(1e-11), 0.5, True),  # null component 5.8e-12, above the 1e-12 cut
    (_near_degenerate(1e-13), 0.5, False),  # 5.8e-14: jet 3 does not move mu
] + [
    # B with normal entries: null directions of mixed signs, where signed zeros reach the
    # thrusts and the LP's ratio candidates tie at +-0 (these seeds make a swap of two
    # candidates, a `<=` for `<` or a dropped `+ 0.0` visible; a mutation check found them)
    (np.random.default_rng(seed).normal(size=(3, 4)), 0.5, True) for seed in (2, 7, 12, 17)
]


def _bits(thrusts):
    return [(type(v), struct.pack("<d", v)) for v in thrusts]


def _wrenches(allocator, t_max, rng):
    """Hostile requests for one geometry: exact boundary combinations a rounding step in and
    out, pure yaw at its limit, signed zeros, tiny ones, requests at the caps, huge and
    random ones at many scales."""
    wrenches = []
    for combo in itertools.product([0.0, 0.5, 1.0], repeat=4):
        w = allocator.B @ (np.array(combo) * t_max)
        for scale in (1.0, 1.0 - 2**-53, 1.0 + 1e-12):
            wrenches.append(w * scale)
    for limit in (allocator._yaw_up, allocator._yaw_down):
        for scale in (1.0, 1.0 - 2**-53, 1.0 + 2**-52, 0.5, 3.0):
            wrenches.append(np.array([0.0, 0.0, limit * t_max * scale]))
    small = [0.0, -0.0, 5e-324, -1e-3 * t_max, t_max]
    wrenches += [np.array(values) for values in itertools.product(small, repeat=3)]
    # at the caps, where a request is cut to the jets' capacity
    force, moment = allocator._force_cap * t_max, allocator._moment_cap * t_max
    for sx, sy, sn in itertools.product([-1.0, 0.0, 1.0], repeat=3):
        for scale in (1.0, 1.0 - 2**-53, 1.0 + 2**-52):
            wrenches.append(np.array([sx * force, 0.5 * sy * force, sn * moment]) * scale)
    wrenches += [np.array([5e-324, -5e-324, 5e-324]), np.array([-0.0, 1e-310, -0.0]),
                 np.array([1e308, -1e308, 1e308]), np.array([-1e300, 0.0, -0.0]),
                 np.array([0.0, 0.0, 1e300]), np.array([0.0, 0.0, -1e300])]
    scales = [5e-324, 1e-310, 1e-12, 1e-3, 0.05, 0.2, 1.0, 10.0, 1e6, 1e300]
    for j in range(200):
        w = rng.normal(size=3) * rng.choice(scales) * t_max
        if j % 3 == 0:
            w[rng.integers(3)] = 0.0
        if j % 5 == 0:
            w[rng.integers(3)] = -0.0
        if j % 7 == 0:
            w[:2] = 0.0  # pure yaw
        wrenches.append(w)
    return wrenches


@pytest.mark.parametrize("k", range(len(_GEOMETRIES)))
def test_allocate_floats_is_the_general_code_bit_for_bit(k):
    B, jet_t_max, fast = _GEOMETRIES[k]
    allocator = JetAllocator(B)
    assert allocator._every_jet_moves_mu == fast
    # the straight-line code is in use exactly where every jet moves mu
    assert (allocator._allocate_floats != allocator._allocate) == fast
    rng = np.random.default_rng(1300 + k)
    fitted = saturated = 0
    for t_max in (jet_t_max, 0.7, 2, np.float64(0.3)):
        for w in _wrenches(allocator, float(t_max), rng):
            request = tuple(w.tolist()) if rng.random() < 0.5 else w
            thrusts = allocator.allocate_floats(request, t_max)
            reference = allocator._allocate(request, t_max)
            assert _bits(thrusts) == _bits(reference), (w.tolist(), t_max)
            if np.allclose(B @ thrusts, w, rtol=0, atol=1e-12 * t_max):
                fitted += 1
            else:
                saturated += 1
    # both paths of the straight-line code were exercised
    assert fitted > 200 and saturated > 200
    w = np.array([0.05, -0.02, 0.01])
    assert allocator.allocate(w, 0.5).tobytes() == np.array(allocator._allocate(w, 0.5)).tobytes()


def test_bad_input_gives_the_general_codes_errors():
    allocator = JetAllocator(allocation_matrix(JetParameters()))
    cases = [((math.nan, 0.0, 0.0), 0.5), ((0.0, math.inf, 0.0), 0.5),
             ((0.0, 0.0, -math.inf), 0.5), ((math.inf, 0.0, 0.0), math.nan),
             ((0.1, 0.0, 0.0), 0.0), ((0.1, 0.0, 0.0), -1.0), ((0.1, 0.0, 0.0), math.inf),
             ((0.1, 0.0, 0.0), math.nan)]
    for wrench, t_max in cases:
        with pytest.raises(ValueError) as fast:
            allocator.allocate_floats(wrench, t_max)
        with pytest.raises(ValueError) as general:
            allocator._allocate(wrench, t_max)
        assert str(fast.value) == str(general.value)
        assert str(fast.value).startswith("allocation: ")


def test_an_allocator_survives_pickling():
    # The straight-line code is a closure; the allocator is rebuilt from B.
    allocator = JetAllocator(allocation_matrix(JetParameters(toe_angle_deg=20.0)))
    copy = pickle.loads(pickle.dumps(allocator))
    assert np.array_equal(copy.B, allocator.B)
    assert copy._allocate_floats != copy._allocate
    for wrench in ([0.1, -0.05, 0.01], [5.0, 1.0, 0.0], [0.0, 0.0, -1.0]):
        assert _bits(copy.allocate_floats(wrench, 0.5)) == _bits(
            allocator.allocate_floats(wrench, 0.5))
