"""Tester 5 of issue 13: run(built=...) must never give a reused diagram's answer where a
fresh build would differ."""

from pathlib import Path

import pytest

from diagrams.scenario import load_scenario
from diagrams.simulation import MakeSimulationDiagram, run

ROOT = Path(__file__).resolve().parents[2]


def test_a_scenario_changed_in_place_after_the_build_is_not_run_in_the_old_diagram():
    # The diagram holds the scenario it was built for; changing that same object (as a
    # user changes random_seed between runs) must not make check_reusable compare the
    # scenario with itself: the jets' thrust limit is baked into the built plant.
    scenario, folder = load_scenario(ROOT / "scenarios" / "paper-textbook-water.yaml",
                                     "simulation_duration: 0.5", 3)
    built = MakeSimulationDiagram(scenario, folder)
    scenario.plant.jets.max_thrust *= 0.25
    with pytest.raises(ValueError, match="another scenario"):
        run(scenario=scenario, base_dir=folder, graphviz=False, built=built)
    scenario.plant.jets.max_thrust *= 4.0  # back as built: reused again
    scenario.random_seed = 8
    assert run(scenario=scenario, base_dir=folder, graphviz=False,
               built=built).summary["seed"] == 8
