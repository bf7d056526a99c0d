"""Benchmark of the ant colony targets on the textbook map (issue: ant colony optimisers).

    python scripts/bench_aco.py --out DIR [--seeds 30]

Targets: the improved ACO's median final length over the seeds within 0.5 % of
the exact optimum, and a median planning time (map -> MAKLINK -> Dijkstra ->
improved ACO at the default iterations) of at most 100 ms. Writes
DIR/bench_aco.json and prints a short table of the stage times.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planning.cli import ArgumentParser, positive_int, run_main
from planning.io import atomic_write_json
from planning.maps import load_map
from planning.planners import plan
from planning.reproduction import stage_times

ROOT = Path(__file__).resolve().parents[1]
TEXTBOOK = ROOT / "data" / "maps" / "textbook-map.yaml"


def main(argv=None) -> int:
    parser = ArgumentParser(prog="bench_aco.py", description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--seeds", type=positive_int, default=30, help="number of seeds")
    args = parser.parse_args(argv)
    spec = load_map(TEXTBOOK)
    exact = plan(spec, "visibility").length
    lengths = [plan(spec, "improved-aco", seed=s).length for s in range(args.seeds)]
    stages = [stage_times(spec, seed=s) for s in range(args.seeds)]
    medians = {k: float(np.median([st[k] for st in stages])) for k in stages[0]}
    ratio = float(np.median(lengths) / exact)
    result = {
        "map": "textbook-map.yaml",
        "seeds": args.seeds,
        "exact_length_m": exact,
        "median_length_m": float(np.median(lengths)),
        "median_ratio_to_exact": ratio,
        "target_ratio": 1.005,
        "median_stage_times_s": medians,
        "target_total_s": 0.100,
    }
    atomic_write_json(Path(args.out) / "bench_aco.json", result)
    print(f"{'stage':<10} {'median [ms]':>12}")
    for k, v in medians.items():
        print(f"{k.removesuffix('_s'):<10} {1000 * v:>12.2f}")
    print(f"median length {result['median_length_m']:.4f} m, ratio to exact {ratio:.4f} "
          f"(target <= 1.005); median total {1000 * medians['total_s']:.1f} ms (target <= 100)")
    return 0


if __name__ == "__main__":
    run_main(main)
