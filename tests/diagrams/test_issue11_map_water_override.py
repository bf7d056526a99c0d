"""Issue 11 (tester): ``map.water`` next to ``map.file`` must not be silently ignored.

The scenario rule is "``map.file`` or the inline fields, never both" (README), enforced
so that a file's fields never silently win. ``map.water`` was added as an inline field
but not to that check: a scenario giving a map file and inline water polygons ran with
the file's water only (or none), the inline polygons dropped without a word and not
even validated. It is now refused like the other inline fields, naming ``map.water``.
"""

from pathlib import Path

import pytest

from diagrams.scenario import ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[2]
POND = "[[[0.2, 0.2], [0.8, 0.2], [0.8, 0.8], [0.2, 0.8]]]"


@pytest.mark.parametrize("scenario", ["paper-experiment-land.yaml", "amphibious-beach.yaml"])
def test_inline_water_next_to_a_map_file_is_refused(scenario):
    with pytest.raises(ScenarioError, match=r"^map\.water: map\.file .* would be ignored"):
        load_scenario(ROOT / "scenarios" / scenario, f"map: {{water: {POND}}}")


def test_inline_water_with_inline_fields_is_used():
    sc, base = load_scenario(None, "map: {bounds: [0, 0, 2, 2], obstacles: [], start: [0.3, 0.3], "
                             f"goal: [1.5, 1.5], water: {POND}}}")
    assert sc.map.water == [[[0.2, 0.2], [0.8, 0.2], [0.8, 0.8], [0.2, 0.8]]]
