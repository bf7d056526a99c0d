"""The allocator's closed-form yaw step against the two-LP reference (allocate_by_lp)."""

import numpy as np
import pytest

from systems.allocation import JetAllocator, JetParameters, allocation_matrix


@pytest.mark.parametrize("toe, angles", [(30.0, [45.0, 135.0, 225.0, 315.0]),
                                         (10.0, [45.0, 135.0, 225.0, 315.0]),
                                         (60.0, [30.0, 150.0, 200.0, 340.0])])
def test_closed_form_yaw_step_equals_the_lp(toe, angles):
    allocator = JetAllocator(allocation_matrix(JetParameters(toe_angle_deg=toe,
                                                             position_angles_deg=angles)))
    rng = np.random.default_rng(4)
    saturated_yaw = 0
    for _ in range(3000):
        wrench = rng.normal(size=3) * rng.choice([0.001, 0.1, 1.0, 10.0])
        t_max = float(rng.choice([0.5, 2.0]))
        fast, reference = allocator.allocate(wrench, t_max), allocator.allocate_by_lp(wrench,
                                                                                       t_max)
        assert fast == pytest.approx(reference, abs=1e-12)
        assert np.all(fast >= 0) and np.all(fast <= t_max)
        # The pure-yaw limit: with the force removed, a moment beyond it is cut to it.
        limit = t_max * (allocator._yaw_up if wrench[2] > 0 else -allocator._yaw_down)
        saturated_yaw += abs(wrench[2]) > limit
    assert saturated_yaw > 100  # the closed form's cut was exercised


def test_yaw_limit_by_hand():
    # Default geometry: jets at 45 + 90 k deg, radius 0.12 m, toe 30 deg. A pure yaw
    # moment uses the two jets whose moment arms r_j sin(135 - toe) have the sign of N,
    # each at T_max (the other two idle): N_max = 2 T_max r_j sin(105 deg).
    allocator = JetAllocator(allocation_matrix(JetParameters()))
    expected = 2 * 0.12 * np.sin(np.radians(105.0))
    assert allocator._yaw_up == pytest.approx(expected, rel=1e-9)
    assert allocator._yaw_down == pytest.approx(-expected, rel=1e-9)
    thrusts = allocator.allocate((0.0, 0.0, 10.0), 0.5)  # far beyond reach
    assert allocator.B @ thrusts == pytest.approx([0.0, 0.0, 0.5 * expected], abs=1e-12)


@pytest.mark.parametrize("toe, angles", [(30.0, [45.0, 135.0, 225.0, 315.0]),
                                         (60.0, [30.0, 150.0, 200.0, 340.0])])
def test_the_whole_request_shortcut_gives_the_lps_thrusts_to_the_last_bit(toe, angles):
    # When the whole request fits, allocate() skips the LP's 16 ratios; the thrusts must be
    # the very floats the LP step gives, whether the request fits (most of these) or not.
    allocator = JetAllocator(allocation_matrix(JetParameters(toe_angle_deg=toe,
                                                             position_angles_deg=angles)))
    rng = np.random.default_rng(9)
    fits = 0
    for _ in range(3000):
        wrench = rng.normal(size=3) * rng.choice([0.001, 0.05, 0.2, 1.0])
        fast = allocator.allocate(wrench, 0.5)
        loop = np.array(allocator._allocate(wrench, 0.5, shortcut=False))
        assert np.array_equal(fast, loop), wrench
        fits += bool(np.allclose(allocator.B @ fast, wrench, atol=1e-12))
    assert 500 < fits < 2500  # both cases were exercised
