"""Regenerate the regression goldens of the shipped scenarios' summaries. Run on purpose only.

    python scripts/update_goldens.py

Writes tests/diagrams/goldens/summaries.json. Review the diff before committing:
a change there is a change of behaviour.
"""

from pathlib import Path

from diagrams.scenario import load_scenario
from diagrams.simulation import run
from planning.cli import ArgumentParser, run_main
from planning.io import atomic_write_json

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "diagrams" / "goldens" / "summaries.json"
KEYS = ("reached_goal", "collided", "time_to_goal_s", "final_position_error_m",
        "min_clearance_m", "hull_clearance_m", "planned_length_m", "travelled_length_m",
        "max_cross_track_error_m", "jet_saturation_fraction", "tracking_lost_s", "sim_time_s",
        "targets_reached", "mission_order", "planner", "plant", "sensor", "controller", "seed",
        "crossings", "planned_travel_time_s", "time_on_land_s", "time_in_water_s")


def main(argv=None) -> int:
    ArgumentParser(prog="update_goldens.py", description=__doc__).parse_args(argv)
    goldens = {}
    for path in sorted((ROOT / "scenarios").glob("*.yaml")):
        scenario, base = load_scenario(path)
        summary = run(scenario=scenario, base_dir=base).summary
        goldens[path.stem] = {k: summary[k] for k in KEYS}
        print(f"{path.stem}: {goldens[path.stem]}")
    atomic_write_json(GOLDEN, goldens)
    print(f"wrote {GOLDEN}")
    return 0


if __name__ == "__main__":
    run_main(main)
