"""Benchmark of the closed-loop simulation speed (real-time factor) against Drake's C++ floor.

    python scripts/bench_simulation.py --out DIR [--repeats 7] [--baseline REV]
        [--scenario NAME ...] [--scenario_text YAML] [--quick]

The real-time factor (RTF) is simulated seconds per wall-clock second of
``Simulator.AdvanceTo``; planning (the initialisation event) is excluded. It
times every shipped scenario (``scenarios/*.yaml``) and a C++ floor probe with
the paper water scenario's event pattern (``diagrams/benchmarking.py``: a C++
LinearSystem plant, the same 50 Hz and 60 Hz events, five loggers, the same
integrator), each ``--repeats`` times, interleaved: repeat 1 of every
scenario and of the floor, then repeat 2, ... so that a change of machine load
hits them all alike. Each runs in its own worker process.

With ``--baseline REV`` (e.g. ``main`` or a commit), REV is checked out into a
temporary git worktree and its scenarios are timed in the same loop, side by
side with this tree's (the order of the two alternates between repeats), and
the report gives the ratio this / baseline per scenario: the median of the
per-repeat ratios, which cancels most of the load drift.

Writes DIR/bench_simulation.json (``scenarios.<name>.rtf_median``,
``floor.rtf_median``, each scenario's ``ratio_to_floor``, and with a baseline
``baseline.<name>.rtf_median`` and ``speedup.<name>``) and prints a table.
Medians are reported: the machine is shared, single runs vary by 2x.
``--quick``: 2 repeats of the paper water scenario and the floor only.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from diagrams.benchmarking import Worker, checkout, remove_checkout, summarise
from planning.cli import ArgumentParser, positive_int, run_main
from planning.io import atomic_write_json

ROOT = Path(__file__).resolve().parents[1]
FLOOR_SCENARIO = "paper-textbook-water"


def main(argv=None) -> int:
    parser = ArgumentParser(prog="bench_simulation.py", description=__doc__)
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--repeats", type=positive_int, default=7,
                        help="runs of each scenario and of the floor probe (>= 1; default 7)")
    parser.add_argument("--baseline", default=None,
                        help="a git revision to time side by side (checked out temporarily)")
    parser.add_argument("--scenario", action="append", default=None,
                        help="time only this shipped scenario (repeatable; default all)")
    parser.add_argument("--scenario_text", default="",
                        help="YAML overrides for every scenario (e.g. a shorter duration)")
    parser.add_argument("--quick", action="store_true",
                        help="2 repeats of paper-textbook-water and the floor (a smoke test)")
    args = parser.parse_args(argv)
    if args.quick:
        args.repeats = min(args.repeats, 2)
        args.scenario = args.scenario or [FLOOR_SCENARIO]
    available = {p.stem: p for p in sorted((ROOT / "scenarios").glob("*.yaml"))}
    names = args.scenario or list(available)
    unknown = [n for n in names if n not in available]
    if unknown:
        raise ValueError(f"--scenario: unknown scenario {unknown[0]!r}; "
                         f"choose from {', '.join(available)}")

    with tempfile.TemporaryDirectory(prefix="bench-baseline-") as tmp:
        baseline_tree = None
        if args.baseline:
            baseline_tree = checkout(ROOT, args.baseline, Path(tmp) / "tree")
        try:
            result = measure(names, args.repeats, args.scenario_text, baseline_tree)
        finally:
            if baseline_tree is not None:
                remove_checkout(ROOT, baseline_tree)
    result["baseline_revision"] = args.baseline
    atomic_write_json(Path(args.out) / "bench_simulation.json", result)
    print_table(result)
    return 0


def measure(names: list[str], repeats: int, overrides: str, baseline_tree: Path | None) -> dict:
    """Time the scenarios (and the baseline's) and the floor probe, interleaved."""
    rtf: dict[str, list[float]] = {n: [] for n in names}
    base_rtf: dict[str, list[float]] = {n: [] for n in names}
    sim_time: dict[str, float] = {}
    floor: list[float] = []
    floor_steps = 0
    floor_path = ROOT / "scenarios" / f"{FLOOR_SCENARIO}.yaml"
    workers = [Worker(ROOT, "this")]
    if baseline_tree is not None:
        workers.append(Worker(baseline_tree, "baseline"))
    try:
        # The floor runs as long as the paper water scenario does.
        floor_time = workers[0].request(scenario=str(floor_path), overrides=overrides)["sim_time_s"]
        for repeat in range(repeats):
            order = workers if repeat % 2 == 0 else workers[::-1]
            for name in names:
                for worker in order:
                    path = worker.tree / "scenarios" / f"{name}.yaml"
                    reply = worker.request(scenario=str(path), overrides=overrides)
                    (rtf if worker is workers[0] else base_rtf)[name].append(
                        reply["real_time_factor"])
                    if worker is workers[0]:
                        sim_time[name] = reply["sim_time_s"]
            reply = workers[0].request(floor=str(floor_path), sim_time=floor_time,
                                       overrides=overrides)
            floor.append(reply["real_time_factor"])
            floor_steps = reply["steps"]
    finally:
        for worker in workers:
            worker.close()
    floor_median = float(np.median(floor))
    result = {
        "repeats": repeats,
        "overrides": overrides,
        "floor": {"rtf_median": floor_median, **_rename(summarise(floor)),
                  "sim_time_s": floor_time, "steps": floor_steps,
                  "what": "C++ LinearSystem plant, ZeroOrderHolds at the sensor and controller "
                          "rates, 3 RandomSources, 5 loggers, the scenario's integrator"},
        "scenarios": {},
    }
    for name in names:
        entry = {"rtf_median": float(np.median(rtf[name])), **_rename(summarise(rtf[name])),
                 "sim_time_s": sim_time[name],
                 "ratio_to_floor": float(np.median(rtf[name])) / floor_median,
                 "ratio_to_floor_per_repeat_median": float(np.median(
                     np.asarray(rtf[name]) / np.asarray(floor)))}
        result["scenarios"][name] = entry
    if baseline_tree is not None:
        result["baseline"] = {}
        result["speedup"] = {}
        for name in names:
            b = np.asarray(base_rtf[name])
            result["baseline"][name] = {"rtf_median": float(np.median(b)), **_rename(summarise(b)),
                                        "ratio_to_floor": float(np.median(b)) / floor_median}
            ratios = np.asarray(rtf[name]) / b
            result["speedup"][name] = {"median_of_ratios": float(np.median(ratios)),
                                       "ratio_of_medians": float(np.median(rtf[name])
                                                                 / np.median(b)),
                                       "values": [float(v) for v in ratios]}
    return result


def _rename(stats: dict) -> dict:
    return {f"rtf_{k}": v for k, v in stats.items() if k != "median"}


def print_table(result: dict) -> None:
    has_base = "baseline" in result
    header = f"{'scenario':<30} {'sim [s]':>7} {'RTF med':>8} {'min':>6} {'max':>6} {'/floor':>7}"
    if has_base:
        header += f" {'base RTF':>9} {'/floor':>7} {'speed-up':>9}"
    print(header)
    for name, r in result["scenarios"].items():
        line = (f"{name:<30} {r['sim_time_s']:>7.1f} {r['rtf_median']:>8.0f} {r['rtf_min']:>6.0f} "
                f"{r['rtf_max']:>6.0f} {r['ratio_to_floor']:>7.3f}")
        if has_base:
            b, s = result["baseline"][name], result["speedup"][name]
            line += (f" {b['rtf_median']:>9.0f} {b['ratio_to_floor']:>7.3f} "
                     f"{s['median_of_ratios']:>8.2f}x")
        print(line)
    f = result["floor"]
    print(f"{'C++ floor probe':<30} {f['sim_time_s']:>7.1f} {f['rtf_median']:>8.0f} "
          f"{f['rtf_min']:>6.0f} {f['rtf_max']:>6.0f} {1.0:>7.3f}")
    print(f"{result['repeats']} interleaved repeats each; RTF = simulated / wall time of "
          "AdvanceTo (planning excluded); speed-up = median of per-repeat ratios")


if __name__ == "__main__":
    run_main(main)
