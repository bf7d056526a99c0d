"""Independent tester's regressions for issue 15 (hostile use of scenarios)."""

from pathlib import Path

import pytest

from diagrams.scenario import load_scenario
from diagrams.simulation import run
from planning.errors import NoPathError

ROOT = Path(__file__).resolve().parents[2]


def test_map_only_textbook_scenario_says_which_radius_blocks_the_path(tmp_path):
    # A first run on the paper's own map (only a map): the default hull radius 0.14 m
    # plus the default margin 0.03 m closes every gap of the 2 x 2 m textbook map. The
    # error must say so (radius and the fields to change), not only "no path".
    path = tmp_path / "s.yaml"
    path.write_text(f"map: {{file: {ROOT / 'data/maps/textbook-map.yaml'}}}\n"
                    "simulation_duration: 1.0\n")
    sc, base = load_scenario(path)
    with pytest.raises(NoPathError) as info:
        run(scenario=sc, base_dir=base)
    message = str(info.value)
    assert "0.17 m" in message  # 0.14 m hull + 0.03 m margin, by hand
    assert "planner.safety_margin" in message and "planner.plan_for_hull" in message
