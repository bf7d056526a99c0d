import math

import numpy as np
import pytest

from systems.allocation import JetAllocator, JetParameters, allocation_matrix


@pytest.fixture
def B():
    return allocation_matrix(JetParameters())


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
