import pytest

from planning.errors import NoPathError
from planning.graph_search import dijkstra


def test_dijkstra_takes_the_cheaper_detour():
    # 0-1-3 costs 1 + 5 = 6; 0-2-3 costs 2 + 2 = 4; 0-3 directly is absent (eq. 1: infinity).
    g = {0: {1: 1.0, 2: 2.0}, 1: {0: 1.0, 3: 5.0}, 2: {0: 2.0, 3: 2.0}, 3: {1: 5.0, 2: 2.0}}
    assert dijkstra(g, 0, 3) == ([0, 2, 3], 4.0)


def test_dijkstra_unreachable_raises():
    with pytest.raises(NoPathError):
        dijkstra({0: {1: 1.0}, 1: {0: 1.0}, 2: {}}, 0, 2)


def test_dijkstra_source_is_target():
    assert dijkstra({0: {}}, 0, 0) == ([0], 0.0)
