"""Benchmark of the closed-loop simulation speed (real-time factor) on the paper scenarios.

    python scripts/bench_simulation.py --out DIR [--repeats 3]

The real-time factor is simulated seconds per wall-clock second of
``Simulator.AdvanceTo``; planning (the initialisation event) is excluded. It
reports the median and the best of the repeats: on a shared machine the best is
the steadier figure of what the code costs. The
target is >= 100 on the paper's water scenario. Writes DIR/bench_simulation.json
and prints a table; also profiles one water run and lists what dominates.
"""

import cProfile
import io
import pstats
from pathlib import Path

import numpy as np

from diagrams.scenario import load_scenario
from diagrams.simulation import run
from planning.cli import ArgumentParser, positive_int, run_main
from planning.io import atomic_write_json

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("paper-*.yaml"))


def main(argv=None) -> int:
    parser = ArgumentParser(prog="bench_simulation.py", description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--repeats", type=positive_int, default=3, help="runs per scenario (>= 1)")
    args = parser.parse_args(argv)
    rows = {}
    for path in SCENARIOS:
        factors, sim, wall = [], [], []
        for _ in range(args.repeats):
            scenario, base = load_scenario(path)
            summary = run(scenario=scenario, base_dir=base).summary
            factors.append(summary["real_time_factor"])
            sim.append(summary["sim_time_s"])
            wall.append(summary["wall_time_s"])
        rows[path.stem] = {"median_real_time_factor": float(np.median(factors)),
                           "best_real_time_factor": float(np.max(factors)),
                           "sim_time_s": float(np.median(sim)),
                           "median_wall_time_s": float(np.median(wall))}
    water = ROOT / "scenarios" / "paper-textbook-water.yaml"
    scenario, base = load_scenario(water)
    profile = cProfile.Profile()
    profile.runcall(run, scenario=scenario, base_dir=base)
    text = io.StringIO()
    pstats.Stats(profile, stream=text).sort_stats("tottime").print_stats(8)
    atomic_write_json(Path(args.out) / "bench_simulation.json",
                      {"scenarios": rows, "target_water_real_time_factor": 100.0,
                       "profile_top": text.getvalue().splitlines()[-12:]})
    print(f"{'scenario':<40} {'sim [s]':>8} {'wall [s]':>9} {'RTF median':>11} {'RTF best':>9}")
    for name, r in rows.items():
        print(f"{name:<40} {r['sim_time_s']:>8.1f} {r['median_wall_time_s']:>9.3f} "
              f"{r['median_real_time_factor']:>11.0f} {r['best_real_time_factor']:>9.0f}")
    print("\nwhere the time goes (one water run, profiled):")
    print("\n".join(text.getvalue().splitlines()[-12:]))
    return 0


if __name__ == "__main__":
    run_main(main)
