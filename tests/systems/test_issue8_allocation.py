"""Independent checks of issue 8's optimal allocation on adversarial inputs.

Expected values by hand for the default geometry (toe 30 deg, r_j = 0.12 m, T_max 0.5 N):
every jet's yaw lever is r_j sin(135 deg - 30 deg) = 0.12 sin 105 deg = 0.11591 m, and
a pure moment uses the two jets of one sign at T_max (their forces cancel), so the yaw
capacity is 2 T_max 0.11591 m. Along +x the two rear jets give 2 T_max cos 30 deg.
"""

import math

import numpy as np
import pytest

from systems.allocation import JetAllocator, JetParameters, allocation_matrix

B = allocation_matrix(JetParameters())
LEVER = 0.12 * math.sin(math.radians(105.0))  # [m]


@pytest.fixture
def allocator():
    return JetAllocator(B)


@pytest.mark.parametrize("wrench", [[math.nan, 0, 0], [0, math.nan, 0], [0, 0, math.nan],
                                    [math.inf, 0, 0], [0, -math.inf, 0], [0, 0, math.inf],
                                    [math.inf, -math.inf, math.inf]])
def test_non_finite_wrench_is_refused_not_turned_into_nan_thrusts(allocator, wrench):
    with pytest.raises(ValueError, match="wrench"):
        allocator.allocate(np.array(wrench), 0.5)


@pytest.mark.parametrize("t_max", [0.0, -1.0, math.nan, math.inf])
def test_bad_max_thrust_is_refused(allocator, t_max):
    with pytest.raises(ValueError, match="max_thrust"):
        allocator.allocate(np.array([0.1, 0.0, 0.0]), t_max)


def test_huge_finite_requests_saturate_along_their_direction(allocator):
    # Pure yaw of 1e308 N m: the yaw capacity 2 T_max lever, no force.
    thrusts = allocator.allocate(np.array([0.0, 0.0, 1e308]), 0.5)
    assert np.all(np.isfinite(thrusts)) and np.all((thrusts >= 0) & (thrusts <= 0.5))
    assert B @ thrusts == pytest.approx([0.0, 0.0, 2 * 0.5 * LEVER], abs=1e-12)
    # Surge of 1e308 N: the two rear jets at T_max, 2 T_max cos 30 deg.
    thrusts = allocator.allocate(np.array([1e308, 0.0, 0.0]), 0.5)
    assert B @ thrusts == pytest.approx([2 * 0.5 * math.cos(math.radians(30)), 0, 0], abs=1e-12)
    # (1e308, 1e308) N: as much force as fits along 45 deg, the same as for (10, 10) N.
    big = B @ allocator.allocate(np.array([1e308, 1e308, 0.0]), 0.5)
    ten = B @ allocator.allocate(np.array([10.0, 10.0, 0.0]), 0.5)
    assert ten[0] > 0.1 and ten[0] == pytest.approx(ten[1], abs=1e-12)
    assert big == pytest.approx(ten, abs=1e-12)
    # 1e308 N m with a 1 N surge: the yaw first, at capacity, then no room for force.
    both = B @ allocator.allocate(np.array([1.0, 0.0, 1e308]), 0.5)
    assert both == pytest.approx([0.0, 0.0, 2 * 0.5 * LEVER], abs=1e-12)


@pytest.mark.parametrize("t_max", [1e-15, 1e-100, 1e-300])
def test_allocation_is_scale_free_in_max_thrust(allocator, t_max):
    # Scaling T_max and the wrench together scales the thrusts: yaw first, then the force.
    rng = np.random.default_rng(3)
    for _ in range(50):
        wrench = rng.normal(size=3) * [0.8, 0.5, 0.08]
        unit = allocator.allocate(wrench / 0.5, 1.0)
        scaled = allocator.allocate(wrench / 0.5 * t_max, t_max)
        assert scaled / t_max == pytest.approx(unit, abs=1e-9)
    # Pure yaw beyond capacity at a tiny T_max: 2 T_max lever.
    thrusts = allocator.allocate(np.array([0.0, 0.0, 1.0]), t_max)
    assert (B @ thrusts)[2] / t_max == pytest.approx(2 * LEVER, rel=1e-9)
