"""Issue 11 (tester): a fastest path that leaves the land and comes back is not found.

Straight shoreline y = 5 m in a 10 x 10 m field, water above, no obstacles; start
(1, 4) and goal (9, 4) both on land, 1 m from the shore; land 0.05 m/s (the scenarios'
sand), water 0.10 m/s, 3 s per crossing. Staying on land takes 8 / 0.05 = 160 s.
Walking to the water, swimming and walking back takes, by Snell's law at both shores
(sin(theta_land) = v_land / v_water = 1/2, so each shore leg runs d = 1/sqrt(3) m
along the shore over its 1 m depth):

    2 * sqrt(1 + d^2) / 0.05 + (8 - 2 d) / 0.10 + 2 * 3 = 120.641 s   (-24.6 %)

Every planner returns the 160 s land path: the field is cut into one land piece and
one water piece sharing one shoreline portal, and a path cannot visit the land piece
(or the portal) twice, so land -> water -> land is not in the search space. gcs is
documented as exact for the weighted-region problem; here it is 33 % slow. Not a
small fix (the decomposition must allow re-entry), so this is marked xfail(strict):
it turns into an XPASS failure the day it is fixed, and the marker must go then.
"""

import math

import pytest

from planning.cost import RobotSpeeds, TravelCost
from planning.maps import parse_map
from planning.planners import plan

SPEC = parse_map({"bounds": [0, 0, 10, 10], "obstacles": [], "start": [1, 4], "goal": [9, 4],
                  "water": [[[0, 5], [10, 5], [10, 10], [0, 10]]]})
D = 1 / math.sqrt(3)
BEST = 2 * math.hypot(1, D) / 0.05 + (8 - 2 * D) / 0.10 + 2 * 3.0  # [s], by hand


def test_the_hand_computed_swim_is_what_the_cost_model_says():
    cost = TravelCost.for_map(SPEC, RobotSpeeds(0.05, 0.10, 3.0))
    e = 1e-6  # just inside the water, so the swim is a swim (2 crossings)
    path = [(1, 4), (1 + D, 5 + e), (9 - D, 5 + e), (9, 4)]
    assert cost.crossings(path) == 2
    assert cost.path_time(path) == pytest.approx(BEST, rel=1e-6)


@pytest.mark.xfail(strict=True, reason="issue 11: land -> water -> land re-entry is not in "
                   "the terrain decomposition's search space (tester finding)")
@pytest.mark.parametrize("planner", ["gcs", "dijkstra", "improved-aco"])
def test_a_planner_finds_the_swim_between_two_beach_points(planner):
    import systems.gcs_planner  # noqa: F401  (registers gcs)

    cost = TravelCost.for_map(SPEC, RobotSpeeds(0.05, 0.10, 3.0))
    result = plan(SPEC, planner, seed=1, cost=cost)
    tolerance = 1e-4 if planner == "gcs" else 0.03
    assert cost.path_time(result.path) <= BEST * (1 + tolerance)
