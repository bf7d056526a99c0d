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
