"""Benchmark of the parallel sweep: 100 closed-loop paper runs with 1 and with 2 workers.

    python scripts/bench_ablation.py --out DIR [--runs 100] [--quick] [--batched-ants]

Targets: 100 runs in at most 15 s with 2 workers, and a speed-up from 1 to
2 workers of at least 1.7x. ``--quick`` runs 10 instead. ``--batched-ants`` plans
with ``planner.aco.batched``. Writes DIR/bench_ablation.json (with the median
planning and simulation time of a run) and prints a table. The machine is
shared: the wall times move with its load.
"""

import json
import time
from pathlib import Path

import numpy as np

from diagrams.ablation import load_sweep, local_executor, run_sweep
from planning.cli import ArgumentParser, positive_int, run_main
from planning.io import atomic_write_json

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    parser = ArgumentParser(prog="bench_ablation.py", description=__doc__)
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--runs", type=positive_int, default=100, help="closed-loop runs (>= 1)")
    parser.add_argument("--quick", action="store_true", help="10 runs (a smoke test)")
    parser.add_argument("--batched-ants", action="store_true",
                        help="plan with batched ants (planner.aco.batched: true)")
    args = parser.parse_args(argv)
    if args.quick:
        args.runs = 10
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sweep_file = out / "bench-sweep.yaml"
    sweep_file.write_text(json.dumps({
        "base": str(ROOT / "scenarios" / "paper-textbook-water.yaml"),
        "seeds": args.runs, "axes": {"planner.kind": ["improved-aco"]},
        **({"overrides": {"planner": {"aco": {"batched": True}}}} if args.batched_ants else {})}))
    sweep = load_sweep(sweep_file)
    times, split = {}, {}
    for workers in (1, 2):
        folder = out / f"workers-{workers}"
        log = folder / "runs.jsonl"
        if log.exists():
            log.unlink()
        t0 = time.perf_counter()
        result = run_sweep(sweep, folder, lambda: local_executor(workers), progress=False)
        times[workers] = time.perf_counter() - t0
        records = result.records
        assert len(records) == args.runs
        # Where a run's time goes (median over the runs): planning, simulation, the rest
        # (imports are done once per worker; building the diagram and the summary remain).
        ok = [r for r in records if r.get("ok")]
        split[workers] = {
            "run_wall_time_s": float(np.median([r["run_wall_time_s"] for r in records])),
            "planning_wall_time_s": float(np.median(
                [r["summary"]["planning_wall_time_s"] for r in ok])) if ok else None,
            "simulation_wall_time_s": float(np.median(
                [r["summary"]["wall_time_s"] for r in ok])) if ok else None}
    result = {"runs": args.runs, "batched_ants": args.batched_ants,
              "wall_time_s": {str(k): v for k, v in times.items()},
              "median_per_run": {str(k): v for k, v in split.items()},
              "speedup_1_to_2": times[1] / times[2], "target_wall_time_2_workers_s": 15.0,
              "target_speedup": 1.7}
    atomic_write_json(out / "bench_ablation.json", result)
    print(f"{'workers':>7} {'wall [s]':>9} {'runs/s':>7} {'run [s]':>8} {'plan [s]':>9} "
          f"{'sim [s]':>8}")
    for w, t in times.items():
        m = split[w]
        print(f"{w:>7} {t:>9.1f} {args.runs / t:>7.2f} {m['run_wall_time_s']:>8.3f} "
              f"{m['planning_wall_time_s'] or 0:>9.3f} {m['simulation_wall_time_s'] or 0:>8.3f}")
    print(f"speed-up 1 -> 2 workers: {result['speedup_1_to_2']:.2f}x (target >= 1.7x); "
          f"2 workers: {times[2]:.1f} s for {args.runs} runs (target <= 15 s)"
          f"{'; batched ants' if args.batched_ants else ''}")
    return 0


if __name__ == "__main__":
    run_main(main)
