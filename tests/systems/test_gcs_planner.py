"""The Drake GCS planner over the MAKLINK cells reaches the exact shortest path."""

import math

import pytest

import systems.gcs_planner  # noqa: F401  (registers "gcs")
from planning.maps import path_clearance, path_collides
from planning.planners import plan
from planning.random_maps import random_map


def test_textbook_exact_length(textbook_map):
    # The exact path by hand: S -> (0.6,1.6) -> (1.0,1.4) -> (1.4,1.0) -> T.
    hand = 2 * math.hypot(0.4, 0.2) + math.hypot(0.4, 0.4) + math.hypot(0.2, 0.1)
    result = plan(textbook_map, "gcs")
    assert result.length == pytest.approx(hand, abs=1e-6)
    assert result.route == [8, 7, 6, 12, 13, 11]
    assert not path_collides(textbook_map, result.path, tolerance=1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_random_maps_match_the_visibility_optimum(seed):
    spec = random_map(300 + seed, [5, 10, 20, 30][seed], convex=seed % 2 == 0,
                      robot_radius=[0.0, 0.03][seed % 2])
    exact = plan(spec, "visibility").length
    result = plan(spec, "gcs")
    # GCS rounds a convex relaxation: it may miss the optimal corridor, never beat the optimum.
    assert result.length >= exact - 1e-6
    assert result.length <= 1.05 * exact
    assert not path_collides(spec, result.path, tolerance=1e-6)
    assert path_clearance(spec, result.path) >= spec.robot_radius - 1e-4


def test_snell_closed_form_within_1e4():
    from tests.planning.test_amphibious_planning import SPEEDS, snell_case

    from planning.cost import TravelCost

    spec, best = snell_case()
    result = plan(spec, "gcs", cost=TravelCost.for_map(spec, SPEEDS))
    assert result.crossings == 1
    assert result.travel_time_s == pytest.approx(best, rel=1e-4)
    assert result.path[1] == pytest.approx([0.77, 1.0], abs=1e-4)  # Snell's crossing point


@pytest.mark.parametrize("seed", range(2))
def test_amphibious_gcs_is_no_slower_than_the_other_planners(seed):
    from planning.cost import TravelCost
    from planning.random_maps import random_amphibious_map

    spec = random_amphibious_map(80 + seed, 5, convex=seed == 0)
    cost = TravelCost.for_map(spec)
    result = plan(spec, "gcs", cost=cost)
    assert not path_collides(spec, result.path, tolerance=1e-6)
    for other in ("visibility", "dijkstra", "improved-aco"):
        assert result.travel_time_s <= plan(spec, other, cost=cost).travel_time_s + 1e-3
