import math

import numpy as np
import pytest

from systems.allocation import JetAllocator, JetParameters, allocation_matrix


#: The hand computations below are for a 15 deg toe angle (the default is 30 deg).
TOE15 = JetParameters(toe_angle_deg=15.0)


@pytest.fixture
def B():
    return allocation_matrix(TOE15)


def test_jet_one_column_by_hand(B):
    # Jet 1 at 45 deg, r = 0.12 m, pushing towards 165 deg: moment r sin(165 - 45 deg).
    c = math.radians(165)
    assert B[:, 0] == pytest.approx([math.cos(c), math.sin(c), 0.12 * math.sin(math.radians(120))])


def test_jets_positively_span(B):
    assert np.allclose(B.sum(axis=1), 0.0)
    assert np.linalg.matrix_rank(B) == 3


@pytest.mark.parametrize("wrench", [[0.5, 0.0, 0.0], [-0.3, 0.05, 0.02], [0.0, 0.0, -0.05],
                                    [0.2, -0.1, 0.03]])
def test_feasible_wrench_is_reproduced(B, wrench):
    thrusts = JetAllocator(B).allocate(np.array(wrench), max_thrust=0.5)
    assert np.all(thrusts >= 0) and np.all(thrusts <= 0.5)
    assert B @ thrusts == pytest.approx(wrench, abs=1e-12)
    assert min(thrusts) == pytest.approx(0.0, abs=1e-12)  # least norm: one jet idles


def test_full_surge_uses_the_two_rear_jets(B):
    top = 2 * 0.5 * math.cos(math.radians(15))
    thrusts = JetAllocator(B).allocate(np.array([top, 0.0, 0.0]), max_thrust=0.5)
    assert thrusts == pytest.approx([0.0, 0.5, 0.5, 0.0])


def test_infeasible_surge_saturates_within_limits(B):
    thrusts = JetAllocator(B).allocate(np.array([5.0, 0.0, 0.0]), max_thrust=0.5)
    assert thrusts == pytest.approx([0.0, 0.5, 0.5, 0.0])


def test_saturation_keeps_the_yaw_moment(B):
    # Full surge plus a small moment does not fit; the moment is kept, surge is cut.
    wrench = np.array([5.0, 0.0, 0.02])
    thrusts = JetAllocator(B).allocate(wrench, max_thrust=0.5)
    achieved = B @ thrusts
    assert np.all(thrusts >= -1e-15) and np.all(thrusts <= 0.5 + 1e-15)
    assert achieved[2] == pytest.approx(0.02, abs=1e-12)
    assert 0 < achieved[0] < 5.0
    # A moment beyond capacity: 2 jets * 0.5 N * 0.1039 m at most.
    big = JetAllocator(B).allocate(np.array([0.0, 0.0, 1.0]), max_thrust=0.5)
    assert (B @ big)[2] == pytest.approx(2 * 0.5 * 0.12 * math.sin(math.radians(120)))


# --- Optimal allocation (issue 8): yaw first, then the largest fraction of the force. ---

M = 0.12 * math.sin(math.radians(120))  # yaw lever of every jet [m]
C15, S15 = math.cos(math.radians(15)), math.sin(math.radians(15))


def test_backward_surge_with_a_moment_by_hand(B):
    # X < 0 with N > 0: Y = 0 and N give T1 = T4 + N/(2M), T3 = T2 + N/(2M), and
    # -X = 2 cos15 (T4 - T2): best T2 = 0, T1 = T_max, so X = -2 cos15 (T_max - N/(2M)).
    n = 0.03
    thrusts = JetAllocator(B).allocate(np.array([-5.0, 0.0, n]), max_thrust=0.5)
    assert B @ thrusts == pytest.approx([-2 * C15 * (0.5 - n / (2 * M)), 0.0, n], abs=1e-12)
    assert thrusts == pytest.approx([0.5, 0.0, n / (2 * M), 0.5 - n / (2 * M)], abs=1e-12)


def test_sway_with_a_moment_by_hand(B):
    # Y > 0 with N > 0 and X = 0: T4 = 0, T1 = T_max, T2 - T3 = T_max - N/M, so the most
    # sway is Y = sin15 (2 T_max - N/M) (0.134 N for N = 0.05 N m).
    n = 0.05
    achieved = B @ JetAllocator(B).allocate(np.array([0.0, 1.0, n]), max_thrust=0.5)
    assert achieved == pytest.approx([0.0, S15 * (1.0 - n / M), n], abs=1e-12)


def _lp_fractions(B, wrench, t_max):
    """The two LPs of the allocation, solved by scipy's HiGHS: (yaw fraction, force fraction)."""
    from scipy.optimize import linprog

    cost = np.array([0, 0, 0, 0, -1.0])
    bounds = [(0, t_max)] * 4 + [(0, 1)]
    yaw = linprog(cost, A_eq=np.hstack([B, [[0], [0], [-wrench[2]]]]), b_eq=np.zeros(3),
                  bounds=bounds, method="highs")
    s = yaw.x[4]
    force = linprog(cost, A_eq=np.hstack([B, [[-wrench[0]], [-wrench[1]], [0]]]),
                    b_eq=[0, 0, s * wrench[2]], bounds=bounds, method="highs")
    assert yaw.status == 0 and force.status == 0
    return s, force.x[4]


@pytest.mark.parametrize("toe, count", [(30.0, 2000), (15.0, 300), (50.0, 300)])
def test_allocation_is_the_linear_programming_optimum(toe, count):
    pytest.importorskip("scipy")
    B = allocation_matrix(JetParameters(toe_angle_deg=toe))
    allocator = JetAllocator(B)
    rng = np.random.default_rng(8)
    saturated = 0
    for _ in range(count):
        wrench = rng.normal(size=3) * [0.8, 0.5, 0.08]
        s, lam = _lp_fractions(B, wrench, 0.5)
        thrusts = allocator.allocate(wrench, 0.5)
        assert np.all(thrusts >= 0) and np.all(thrusts <= 0.5)
        achieved = B @ thrusts
        assert achieved[2] == pytest.approx(s * wrench[2], abs=1e-9)  # yaw first
        assert achieved[:2] == pytest.approx(lam * wrench[:2], abs=1e-7)  # along the force
        saturated += lam < 1 - 1e-9
    assert saturated > count / 2  # the cases that matter were exercised


def test_geometry_without_full_rank_is_refused():
    B = allocation_matrix(TOE15)
    B[1] = 0.0  # no sway at all
    with pytest.raises(ValueError, match="jets: .*rank"):
        JetAllocator(B)
