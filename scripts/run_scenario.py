"""Run one closed-loop scenario and write its files.

    python scripts/run_scenario.py SCENARIO.yaml --out DIR [--seed N] [--scenario_text YAML]
        [--no-replay] [--meshcat] [--animate [{gif,mp4}]]

Writes DIR/trajectory.csv, DIR/summary.json, DIR/trajectory.png,
DIR/diagram.dot and DIR/replay.html (a Meshcat replay; --no-replay skips it),
each atomically, and prints a one-line summary. --meshcat shows the run live in
a Meshcat server (at real time unless simulator_config.target_realtime_rate is
set) and prints its URL; --animate writes DIR/trajectory.gif (or .mp4). Bad
input exits 2 with one line on stderr.
"""

from __future__ import annotations

from pathlib import Path

from planning.cli import ArgumentParser, run_main


def main(argv=None) -> int:
    parser = ArgumentParser(prog="run_scenario.py", description=__doc__.splitlines()[0])
    parser.add_argument("scenario", help="scenario file (YAML)")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--seed", type=int, help="overrides random_seed")
    parser.add_argument("--scenario_text", default="", help="YAML overrides, applied last")
    parser.add_argument("--no-replay", action="store_true", help="do not write DIR/replay.html")
    parser.add_argument("--meshcat", action="store_true", help="show the run live in Meshcat")
    parser.add_argument("--animate", nargs="?", const="gif", choices=("gif", "mp4"),
                        help="write DIR/trajectory.gif (default) or .mp4, a top view for slides")
    args = parser.parse_args(argv)

    from diagrams.scenario import load_scenario
    from diagrams.replay import start_live_view, write_views
    from diagrams.simulation import run, summary_line, write_outputs

    scenario, base = load_scenario(args.scenario, args.scenario_text, args.seed)
    if not scenario.name:
        scenario.name = Path(args.scenario).stem
    meshcat = start_live_view(scenario) if args.meshcat else None
    result = run(scenario=scenario, base_dir=base, meshcat=meshcat)
    write_outputs(result, Path(args.out))
    write_views(result, scenario, Path(args.out), not args.no_replay, args.animate, meshcat)
    print(summary_line(result.summary))
    return 0


if __name__ == "__main__":
    run_main(main)
