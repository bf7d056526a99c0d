"""Run an ablation sweep: every combination of axis values over seeds, in parallel.

    python scripts/ablate.py SWEEP.yaml --out DIR [--workers N] [--scheduler ADDRESS]
        [--resume] [--no-progress]

Local processes (spawn) by default; ``--scheduler tcp://HOST:PORT`` sends the runs
to a Dask distributed cluster instead (needs the ``dask`` extra). Each finished
run is appended to DIR/runs.jsonl at once; ``--resume`` skips finished runs.
Writes DIR/summary.json, DIR/summary.md and DIR/box_<axis>.png. Bad input exits 2.
"""

import time
from pathlib import Path

from planning.cli import ArgumentParser, positive_int, run_main


def main(argv=None) -> int:
    parser = ArgumentParser(prog="ablate.py", description=__doc__.splitlines()[0])
    parser.add_argument("sweep", help="sweep file (YAML)")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--workers", type=positive_int, default=2, help="local worker processes (>= 1)")
    parser.add_argument("--scheduler", help="address of a Dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--resume", action="store_true", help="continue DIR/runs.jsonl")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)

    from diagrams.ablation import load_sweep, local_executor, markdown, run_sweep, summarise
    from diagrams.plotting import ablation_figure, save_figure
    from planning.io import atomic_write_json, atomic_write_text

    sweep = load_sweep(args.sweep)
    out = Path(args.out)
    client = None
    if args.scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise ValueError("--scheduler: needs Dask: pip install -e '.[dask]'") from None
        try:
            client = Client(args.scheduler, timeout=10)
        except (OSError, TimeoutError) as e:
            raise ValueError(f"--scheduler: cannot reach {args.scheduler} ({e})") from None
        executor = client.get_executor()
    else:
        executor = local_executor(args.workers)
    t0 = time.perf_counter()
    try:
        records = run_sweep(sweep, out, executor, resume=args.resume,
                            progress=not args.no_progress)
    finally:
        executor.shutdown(wait=True)
        if client is not None:
            client.close()
    wall = time.perf_counter() - t0
    table = summarise(records, sweep.axes)
    atomic_write_json(out / "summary.json", {"axes": table, "runs": len(records),
                                             "wall_time_s": wall})
    text = markdown(table)
    atomic_write_text(out / "summary.md", text)
    for axis, values in sweep.axes.items():
        save_figure(ablation_figure(records, axis, values),
                    out / f"box_{axis.replace('.', '_')}.png")
    failed = sum(not r.get("ok") for r in records)
    print(text)
    print(f"{len(records)} runs ({failed} failed to build) in {wall:.1f} s; wrote {out}/")
    return 0


if __name__ == "__main__":
    run_main(main)
