"""Planner benchmark: every planner against the exact optimum on a map suite, and scaling.

    python scripts/bench_planning.py --out DIR [--quick | --small] [--aco-seeds 10] [--no-scaling]

Suite: the two reference maps and 60 seeded random maps (5-40 obstacles,
convex and star-shaped, robot radius 0 and 0.03 m, 3 seeds each); ``--small``
uses 4 random maps (for the tests); ``--quick`` 8 (5 and 20 obstacles, both shapes
and radii, 1 seed), 3 seeds per ant colony and a scaling study up to 50 obstacles. Planners: dijkstra, aco and improved-aco (``--aco-seeds``
seeds each), visibility (exact) and gcs (Drake GraphOfConvexSets). Writes
DIR/results.json, DIR/results.md, DIR/ratios.png and DIR/scaling.png.
"""

from pathlib import Path

import systems.gcs_planner  # noqa: F401  (registers the gcs planner)
from diagrams.plotting import ratio_figure, save_figure, scaling_figure
from diagrams.reports import REFERENCE_MAPS
from planning.benchmark import (
    corridor_summary,
    evaluate,
    markdown,
    random_suite,
    scaling,
    summarise_planner,
)
from planning.cli import ArgumentParser, positive_int, run_main
from planning.io import atomic_write_json, atomic_write_text
from planning.maps import load_map

PLANNERS = ("dijkstra", "aco", "improved-aco", "visibility", "gcs")


def main(argv=None) -> int:
    parser = ArgumentParser(prog="bench_planning.py", description=__doc__)
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--small", action="store_true", help="a small suite (for tests)")
    parser.add_argument("--aco-seeds", type=positive_int, default=10, help="seeds per ant colony (>= 1)")
    parser.add_argument("--no-scaling", action="store_true", help="skip the scaling study")
    parser.add_argument("--quick", action="store_true",
                        help="8 random maps, 3 ACO seeds, scaling up to 50 obstacles")
    args = parser.parse_args(argv)
    if args.quick and args.aco_seeds == 10:
        args.aco_seeds = 3
    out = Path(args.out)
    suite = {name: load_map(path) for name, path in REFERENCE_MAPS.items()}
    if args.small:
        suite.update(random_suite(counts=(5, 20), seeds=(0,), radii=(0.0,)))
    elif args.quick:
        suite.update(random_suite(counts=(5, 20), seeds=(0,)))
    else:
        suite.update(random_suite())
    results = {}
    for k, (name, spec) in enumerate(suite.items(), 1):
        results[name] = evaluate(spec, PLANNERS, args.aco_seeds)
        print(f"\r[{k}/{len(suite)}] {name:<28}", end="", flush=True)
    print()
    summary = {p: summarise_planner(results, p) for p in PLANNERS}
    random_only = {k: v for k, v in results.items() if k not in REFERENCE_MAPS}
    summary_random = {p: summarise_planner(random_only, p) for p in PLANNERS}
    scale = None if args.no_scaling else scaling(
        counts=(5, 10, 20) if args.small else (5, 10, 20, 50) if args.quick
        else (5, 10, 20, 50, 100, 200),
        seeds=(0,) if args.small or args.quick else (0, 1, 2))
    corridor = corridor_summary(random_only)
    table = ("All maps:\n\n" + markdown(summary, None) + "\nRandom maps only:\n\n"
             + markdown(summary_random, scale, corridor))
    atomic_write_json(out / "results.json", {"maps": results, "summary": summary,
                                             "summary_random": summary_random,
                                             "corridor_random": corridor,
                                             "scaling": scale})
    atomic_write_text(out / "results.md", table)
    save_figure(ratio_figure(results, PLANNERS), out / "ratios.png")
    if scale:
        save_figure(scaling_figure(scale), out / "scaling.png")
    print(table)
    return 0


if __name__ == "__main__":
    run_main(main)
