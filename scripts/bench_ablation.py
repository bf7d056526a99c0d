"""Benchmark of the parallel sweep: 100 closed-loop paper runs with 1 and with 2 workers.

    python scripts/bench_ablation.py --out DIR [--runs 100] [--quick]

Targets: 100 runs in at most 2 minutes with 2 workers, and a speed-up from 1 to
2 workers of at least 1.7x. ``--quick`` runs 10 instead. Writes
DIR/bench_ablation.json and prints a table.
"""

import json
import time
from pathlib import Path

from diagrams.ablation import load_sweep, local_executor, run_sweep
from planning.cli import ArgumentParser, positive_int, run_main
from planning.io import atomic_write_json

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    parser = ArgumentParser(prog="bench_ablation.py", description=__doc__)
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--runs", type=positive_int, default=100, help="closed-loop runs (>= 1)")
    parser.add_argument("--quick", action="store_true", help="10 runs (a smoke test)")
    args = parser.parse_args(argv)
    if args.quick:
        args.runs = 10
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sweep_file = out / "bench-sweep.yaml"
    sweep_file.write_text(json.dumps({
        "base": str(ROOT / "scenarios" / "paper-textbook-water.yaml"),
        "seeds": args.runs, "axes": {"planner.kind": ["improved-aco"]}}))
    sweep = load_sweep(sweep_file)
    times = {}
    for workers in (1, 2):
        folder = out / f"workers-{workers}"
        log = folder / "runs.jsonl"
        if log.exists():
            log.unlink()
        t0 = time.perf_counter()
        result = run_sweep(sweep, folder, lambda: local_executor(workers), progress=False)
        times[workers] = time.perf_counter() - t0
        assert len(result.records) == args.runs
    result = {"runs": args.runs, "wall_time_s": {str(k): v for k, v in times.items()},
              "speedup_1_to_2": times[1] / times[2], "target_wall_time_2_workers_s": 120.0,
              "target_speedup": 1.7}
    atomic_write_json(out / "bench_ablation.json", result)
    print(f"{'workers':>7} {'wall [s]':>9} {'runs/s':>7}")
    for w, t in times.items():
        print(f"{w:>7} {t:>9.1f} {args.runs / t:>7.2f}")
    print(f"speed-up 1 -> 2 workers: {result['speedup_1_to_2']:.2f}x (target >= 1.7x); "
          f"2 workers: {times[2]:.1f} s for {args.runs} runs (target <= 120 s)")
    return 0


if __name__ == "__main__":
    run_main(main)
