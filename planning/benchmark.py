"""The planner benchmark as data: a map suite, every planner against the exact optimum, scaling.

Pure Python (no Drake): planners registered from outside (``gcs``) are run when
registered. ``scripts/bench_planning.py`` writes the files and figures.
"""

import math
import time
from typing import Any

import numpy as np

from planning.aco import AcoParameters, optimise_route
from planning.errors import PlanningError
from planning.maklink import build_maklink_graph
from planning.maps import MapSpec, build_configuration_space, path_clearance, path_collides
from planning.planners import dijkstra_route, plan
from planning.random_maps import random_map

SEEDED = ("aco", "improved-aco")


def random_suite(counts=(5, 10, 20, 30, 40), seeds=(0, 1, 2), radii=(0.0, 0.03)
                 ) -> dict[str, MapSpec]:
    """Seeded random maps of graded difficulty: every count x convexity x radius x seed."""
    suite = {}
    for n in counts:
        for convex in (True, False):
            for radius in radii:
                for seed in seeds:
                    name = f"n{n}-{'convex' if convex else 'star'}-r{radius:g}-s{seed}"
                    suite[name] = random_map(1000 * n + seed, n, convex=convex,
                                             robot_radius=radius)
    return suite


def evaluate(spec: MapSpec, planners, aco_seeds: int) -> dict[str, Any]:
    """Run each planner on one map; compare with the exact (visibility) length.

    Returns:
        {"exact_length_m", "planners": {name: [run, ...]}} where each run has
        success, collision_free, length_m, ratio, time_s (and error on failure).
    """
    exact = plan(spec, "visibility").length
    out: dict[str, Any] = {"exact_length_m": exact, "planners": {}}
    for name in planners:
        runs = []
        for seed in range(aco_seeds if name in SEEDED else 1):
            try:
                r = plan(spec, name, seed=seed)
            except PlanningError as e:
                runs.append({"success": False, "collision_free": False, "error": str(e)})
                continue
            free = (not path_collides(spec, r.path, tolerance=1e-6)
                    and path_clearance(spec, r.path) >= spec.robot_radius - 1e-4)
            runs.append({"success": True, "collision_free": bool(free), "length_m": r.length,
                         "ratio": r.length / exact, "time_s": r.time_s})
        out["planners"][name] = runs
    return out


def summarise_planner(results: dict[str, dict[str, Any]], name: str) -> dict[str, float]:
    """Success and collision-free rates, length ratio (median, p95, max), time (median, p95)."""
    runs = [run for r in results.values() for run in r["planners"].get(name, [])]
    ok = [run for run in runs if run["success"]]
    ratios = np.array([run["ratio"] for run in ok]) if ok else np.array([math.nan])
    times = np.array([run["time_s"] for run in ok]) if ok else np.array([math.nan])
    return {
        "runs": len(runs),
        "success_rate": len(ok) / len(runs) if runs else math.nan,
        "collision_free_rate": sum(run["collision_free"] for run in runs) / len(runs)
        if runs else math.nan,
        "ratio_median": float(np.median(ratios)),
        "ratio_p95": float(np.percentile(ratios, 95)),
        "ratio_max": float(np.max(ratios)),
        "time_median_ms": float(1000 * np.median(times)),
        "time_p95_ms": float(1000 * np.percentile(times, 95)),
    }


def scaling(counts=(5, 10, 20, 50, 100, 200), seeds=(0, 1, 2)) -> dict[str, Any]:
    """Wall time [s] of each stage (MAKLINK incl. configuration space, Dijkstra, improved ACO)
    against the number of obstacles, and the fitted growth exponents (log-log slope)."""
    stages = {"maklink": [], "dijkstra": [], "aco": []}
    for n in counts:
        per_seed = {k: [] for k in stages}
        for seed in seeds:
            spec = random_map(7000 + 10 * n + seed, n)
            t0 = time.perf_counter()
            graph = build_maklink_graph(build_configuration_space(spec))
            t1 = time.perf_counter()
            route, _ = dijkstra_route(graph)
            t2 = time.perf_counter()
            optimise_route(graph, route, AcoParameters(), improved=True, seed=seed)
            t3 = time.perf_counter()
            for k, v in zip(stages, (t1 - t0, t2 - t1, t3 - t2)):
                per_seed[k].append(v)
        for k in stages:
            stages[k].append(float(np.median(per_seed[k])))
    exponents = {k: growth_exponent(counts, v) for k, v in stages.items()}
    return {"obstacles": list(counts), "median_time_s": stages, "growth_exponent": exponents}


def growth_exponent(x, y) -> float:
    """Least-squares slope of log y against log x."""
    lx, ly = np.log(np.asarray(x, dtype=float)), np.log(np.maximum(np.asarray(y), 1e-12))
    return float(np.polyfit(lx, ly, 1)[0])


def markdown(summary: dict[str, dict[str, float]], scale: dict[str, Any] | None) -> str:
    """Tables of the planner summary and of the scaling."""
    lines = ["| planner | runs | success | collision-free | ratio median | ratio p95 | "
             "ratio max | time median [ms] | time p95 [ms] |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for name, s in summary.items():
        lines.append(f"| {name} | {s['runs']} | {s['success_rate']:.3f} | "
                     f"{s['collision_free_rate']:.3f} | {s['ratio_median']:.4f} | "
                     f"{s['ratio_p95']:.4f} | {s['ratio_max']:.4f} | {s['time_median_ms']:.1f} | "
                     f"{s['time_p95_ms']:.1f} |")
    if scale:
        lines += ["", "| obstacles | " + " | ".join(f"{k} [ms]" for k in scale["median_time_s"])
                  + " |", "|---:|" + "---:|" * len(scale["median_time_s"])]
        for i, n in enumerate(scale["obstacles"]):
            row = " | ".join(f"{1000 * v[i]:.1f}" for v in scale["median_time_s"].values())
            lines.append(f"| {n} | {row} |")
        lines.append("| growth exponent | " + " | ".join(
            f"{e:.2f}" for e in scale["growth_exponent"].values()) + " |")
    return "\n".join(lines) + "\n"
