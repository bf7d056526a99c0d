"""Benchmark of the ant colony targets on the textbook map (issue: ant colony optimisers).

    python scripts/bench_aco.py --out DIR [--seeds 30]

Targets: the improved ACO's median final length over the seeds within 0.5 % of
the exact optimum, and a median planning time (map -> MAKLINK -> Dijkstra ->
improved ACO at the default iterations) of at most 100 ms. Also one row per
colony with and without local search (``aco``, ``improved-aco``, ``aco+ls``,
``improved-aco+ls``, ``improved-aco+ls+routes``; see ``planning.benchmark.VARIANTS``):
median, p95 and max ratio to the exact optimum, the median ratio of the grid
walk before the polish, and the median planning time. Writes DIR/bench_aco.json
and prints short tables.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from planning.benchmark import VARIANTS
from planning.cli import ArgumentParser, positive_int, run_main
from planning.io import atomic_write_json
from planning.maps import load_map
from planning.planners import plan
from planning.reproduction import stage_times

ROOT = Path(__file__).resolve().parents[1]
TEXTBOOK = ROOT / "data" / "maps" / "textbook-map.yaml"
ROWS = ("aco", "improved-aco", *VARIANTS)


def row(spec, name: str, seeds: int, exact: float) -> dict:
    """Ratio to exact (median, p95, max), grid walk before polish, time (median) of one row."""
    planner, options = VARIANTS.get(name, (name, None))
    runs = [plan(spec, planner, seed=s, aco_options=options) for s in range(seeds)]
    ratios = np.array([r.length for r in runs]) / exact
    before = [r.length_before_polish / exact for r in runs if r.length_before_polish is not None]
    return {"ratio_median": float(np.median(ratios)), "ratio_p95": float(np.percentile(ratios, 95)),
            "ratio_max": float(np.max(ratios)),
            "ratio_before_polish_median": float(np.median(before)) if before else None,
            "time_median_ms": float(1000 * np.median([r.time_s for r in runs]))}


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
    rows = {name: row(spec, name, args.seeds, exact) for name in ROWS}
    result = {
        "map": "textbook-map.yaml",
        "seeds": args.seeds,
        "exact_length_m": exact,
        "median_length_m": float(np.median(lengths)),
        "median_ratio_to_exact": ratio,
        "target_ratio": 1.005,
        "median_stage_times_s": medians,
        "target_total_s": 0.100,
        "rows": rows,
    }
    atomic_write_json(Path(args.out) / "bench_aco.json", result)
    print(f"{'stage':<10} {'median [ms]':>12}")
    for k, v in medians.items():
        print(f"{k.removesuffix('_s'):<10} {1000 * v:>12.2f}")
    print(f"median length {result['median_length_m']:.4f} m, ratio to exact {ratio:.4f} "
          f"(target <= 1.005); median total {1000 * medians['total_s']:.1f} ms (target <= 100)")
    print(f"\n{'row':<24} {'median':>8} {'p95':>8} {'max':>8} {'grid walk':>10} {'time [ms]':>10}")
    for name, r in rows.items():
        before = "-" if r["ratio_before_polish_median"] is None else \
            f"{r['ratio_before_polish_median']:.4f}"
        print(f"{name:<24} {r['ratio_median']:>8.4f} {r['ratio_p95']:>8.4f} {r['ratio_max']:>8.4f} "
              f"{before:>10} {r['time_median_ms']:>10.1f}")
    return 0


if __name__ == "__main__":
    run_main(main)
