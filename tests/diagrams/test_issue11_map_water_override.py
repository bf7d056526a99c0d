"""Issue 11 (tester): ``map.water`` next to ``map.file`` must not be silently ignored.

A scenario that gives a map file and inline water polygons (to flood part of an existing
map) got the file's water only: the inline polygons were dropped without a word, and
malformed ones were not even checked. They now replace the file's water, validated like
a map file's (an error names ``map.water[k]``).
"""

from pathlib import Path

import pytest

from diagrams.scenario import MapSection, resolve_map
from planning.errors import MapError

ROOT = Path(__file__).resolve().parents[2]
POND = [[[0.2, 0.2], [0.8, 0.2], [0.8, 0.8], [0.2, 0.8]]]


def test_inline_water_overrides_the_map_files_water():
    spec = resolve_map(MapSection(file="data/maps/textbook-map.yaml", water=POND), ROOT)
    assert [[list(v) for v in p] for p in spec.water] == POND
    beach = resolve_map(MapSection(file="data/maps/amphibious-beach.yaml", water=POND), ROOT)
    assert [[list(v) for v in p] for p in beach.water] == POND


def test_bad_inline_water_next_to_a_file_names_the_field():
    with pytest.raises(MapError, match=r"^map\.water\[0\]: a polygon needs at least 3"):
        resolve_map(MapSection(file="data/maps/textbook-map.yaml",
                               water=[[[0.0, 0.0], [1.0, 1.0]]]), ROOT)


def test_no_inline_water_keeps_the_files():
    spec = resolve_map(MapSection(file="data/maps/amphibious-beach.yaml"), ROOT)
    assert len(spec.water) == 1 and spec.water[0][0] == (0.0, 1.35)
