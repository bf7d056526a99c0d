"""Run one closed-loop scenario and write its files.

    python scripts/run_scenario.py SCENARIO.yaml --out DIR [--seed N] [--scenario_text YAML]

Writes DIR/trajectory.csv, DIR/summary.json, DIR/trajectory.png and
DIR/diagram.dot (each atomically) and prints a one-line summary. Bad input exits
2 with one line on stderr.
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
    args = parser.parse_args(argv)

    from diagrams.scenario import load_scenario
    from diagrams.simulation import run, summary_line, write_outputs

    scenario, base = load_scenario(args.scenario, args.scenario_text, args.seed)
    if not scenario.name:
        scenario.name = Path(args.scenario).stem
    result = run(scenario=scenario, base_dir=base)
    write_outputs(result, Path(args.out))
    print(summary_line(result.summary))
    return 0


if __name__ == "__main__":
    run_main(main)
