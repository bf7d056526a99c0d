"""Batched ants (planner.aco.batched): the vectorised roulette and local update, by hand."""

import numpy as np
import pytest

from planning.aco import AcoParameters, _batched_choice, optimise_route, roulette, roulette_rows
from planning.errors import ParameterError
from planning.maklink import build_maklink_graph
from planning.maps import build_configuration_space
from planning.planners import dijkstra_route, plan


def test_roulette_rows_is_roulette_per_row():
    rng = np.random.default_rng(1)
    weights = rng.random((200, 7)) ** 3
    weights[5] = 0.0  # all-zero row: uniform choice
    weights[9, 3] = np.inf  # non-finite row: uniform choice
    draws = rng.random(200)
    draws[0] = 0.0
    expected = [roulette(w, u) for w, u in zip(weights, draws)]
    assert roulette_rows(weights, draws).tolist() == expected


def test_roulette_rows_by_hand():
    # Cumulative weights 1, 3, 6 of total 6: draw 0.1 -> 0.6 -> point 0; 0.5 -> 3.0 -> point 2
    # (3.0 is not below the cumulative 3, as in searchsorted(side="right")); 0.99 -> point 2.
    w = np.array([[1.0, 2.0, 3.0]] * 3)
    assert roulette_rows(w, np.array([0.1, 0.5, 0.99])).tolist() == [0, 2, 2]


def test_local_update_of_a_point_chosen_c_times_is_eq9_applied_c_times():
    p = AcoParameters(rho=0.1, tau0=0.0005, batched=True)
    tau = np.array([0.01, 0.02, 0.03])
    # Weights only on point 1 (eta^beta zero elsewhere): all three ants choose it.
    eta_rows = np.array([[0.0, 1.0, 0.0]] * 3)
    chosen = _batched_choice(tau, eta_rows, p, None, np.array([0.2, 0.5, 0.9]))
    assert chosen.tolist() == [1, 1, 1]
    expected = 0.02
    for _ in range(3):  # eq. 9 three times
        expected = 0.9 * expected + 0.1 * 0.0005
    assert tau == pytest.approx([0.01, expected, 0.03], rel=1e-12)


def test_all_ants_see_the_pheromone_as_it_stood():
    # Weights (1, 1), both draws 0.48: 0.48 * 2 = 0.96 < 1, so both ants take point 0.
    # Sequentially, ant 1's local update would lower point 0 to 0.9 + 0.1 * 0.0005 = 0.90005,
    # and ant 2 (0.48 * 1.90005 = 0.912 > 0.90005) would take point 1.
    p = AcoParameters(batched=True)
    tau = np.array([1.0, 1.0])
    chosen = _batched_choice(tau, np.ones((2, 2)), p, None, np.array([0.48, 0.48]))
    assert chosen.tolist() == [0, 0]
    assert roulette(np.array([0.90005, 1.0]), 0.48) == 1


@pytest.fixture
def textbook_route(textbook_map):
    graph = build_maklink_graph(build_configuration_space(textbook_map))
    route, _ = dijkstra_route(graph)
    return graph, route


@pytest.mark.parametrize("improved", [False, True])
def test_one_ant_batched_is_the_sequential_colony(textbook_route, improved):
    graph, route = textbook_route
    a = optimise_route(graph, route, AcoParameters(ants=1, iterations=20), improved=improved,
                       seed=5)
    b = optimise_route(graph, route, AcoParameters(ants=1, iterations=20, batched=True),
                       improved=improved, seed=5)
    assert a.gammas == b.gammas
    assert a.history == pytest.approx(b.history, rel=1e-12)


def test_batched_is_seeded_and_never_longer_than_dijkstra(textbook_route):
    graph, route = textbook_route
    p = AcoParameters(iterations=30, batched=True)
    a = optimise_route(graph, route, p, improved=True, seed=2)
    b = optimise_route(graph, route, p, improved=True, seed=2)
    assert a.history == b.history and a.gammas == b.gammas
    assert a.length <= a.initial_length


def test_batched_option_reaches_the_planner(textbook_map):
    a = plan(textbook_map, "improved-aco", seed=3, aco_options={"iterations": 10})
    b = plan(textbook_map, "improved-aco", seed=3, aco_options={"iterations": 10,
                                                                "batched": True})
    # Same seed and draws, another order of moves: other colonies (so the option got through).
    assert a.history != b.history


def test_batched_must_be_a_bool():
    with pytest.raises(ParameterError, match="^batched: expected true or false"):
        AcoParameters(batched=1)
