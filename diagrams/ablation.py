"""Ablation sweeps: the cross product of scenario-field values over seeds, run in parallel.

A sweep file (YAML)::

    base: ../scenarios/paper-textbook-water.yaml  # scenario, relative to the sweep file
    seeds: 20                                     # random_seed 0..19 for every combination
    overrides: {simulation_duration: 90.0}        # optional, applied to the base first
    axes:                                         # dotted scenario field -> values
      planner.kind: [aco, improved-aco, dijkstra]
      sensor.ndi.dropout_probability: [0.0, 0.2]

Each run builds its diagram inside the worker process (Drake diagrams are not
picklable), so any ``concurrent.futures`` executor works: local processes with
the ``spawn`` start method by default, or a Dask cluster's executor. Every
finished run is appended at once as one JSON line to ``runs.jsonl``; a
``--resume`` skips the runs already there (a torn last line from a crash is
ignored and that run is done again).
"""

import concurrent.futures
import dataclasses
import itertools
import json
import math
import multiprocessing
import os
import sys
import time
from pathlib import Path
from typing import Any, Iterable

import numpy as np
import yaml

from diagrams.scenario import ScenarioError, load_scenario
from planning.io import load_yaml, read_text

METRICS = (
    ("time_to_goal_s", "time to goal [s]"),
    ("max_cross_track_error_m", "max cross-track error [m]"),
    ("hull_clearance_m", "hull clearance [m]"),
)


class SweepError(ValueError):
    """A sweep file is malformed."""


@dataclasses.dataclass
class Sweep:
    """A validated sweep."""

    base: Path  # the base scenario file
    seeds: list[int]
    overrides: dict[str, Any]
    axes: dict[str, list[Any]]

    def runs(self) -> list[dict[str, Any]]:
        """Every run: its id, axis values, seed and the scenario overrides (nested YAML data)."""
        names = list(self.axes)
        out = []
        for values in itertools.product(*(self.axes[n] for n in names)):
            for seed in self.seeds:
                point = dict(zip(names, values))
                overrides = _deep_merge(self.overrides, _nested(point))
                run_id = ";".join([*(f"{n}={v}" for n, v in point.items()), f"seed={seed}"])
                out.append({"run_id": run_id, "axes": point, "seed": seed,
                            "base": str(self.base), "overrides": overrides})
        return out


def _nested(point: dict[str, Any]) -> dict[str, Any]:
    """{"a.b": 1} -> {"a": {"b": 1}}."""
    out: dict[str, Any] = {}
    for dotted, value in point.items():
        node = out
        keys = dotted.split(".")
        for key in keys[:-1]:
            node = node.setdefault(key, {})
        node[keys[-1]] = value
    return out


def _deep_merge(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    out = dict(a)
    for key, value in b.items():
        out[key] = _deep_merge(out[key], value) if isinstance(value, dict) and isinstance(
            out.get(key), dict) else value
    return out


def load_sweep(path: str | Path) -> Sweep:
    """Read and validate a sweep file; every combination is checked against the scenario schema.

    Raises:
        SweepError, ScenarioError: naming the field and the problem.
    """
    path = Path(path)
    try:
        data = load_yaml(read_text(path, "sweep file", SweepError))
    except yaml.YAMLError as e:
        raise SweepError(f"sweep file {path}: not valid YAML ({' '.join(str(e).split())})") \
            from None
    if not isinstance(data, dict):
        raise SweepError(f"sweep file {path}: expected a mapping with base, seeds, axes")
    unknown = sorted(set(data) - {"base", "seeds", "overrides", "axes"})
    if unknown:
        raise SweepError(f"{unknown[0]}: unknown sweep key (known: base, seeds, overrides, axes)")
    if not isinstance(data.get("base"), str):
        raise SweepError("base: expected the path of a scenario file")
    base = (path.parent / data["base"]).resolve()
    if not base.is_file():
        raise SweepError(f"base: scenario file not found: {base}")
    seeds = data.get("seeds", 1)
    if isinstance(seeds, bool) or not (isinstance(seeds, int) or (
            isinstance(seeds, list) and all(isinstance(s, int) and s >= 0 for s in seeds))):
        raise SweepError(f"seeds: expected a count or a list of seeds >= 0, got {seeds!r}")
    if isinstance(seeds, int):
        if seeds < 1:
            raise SweepError(f"seeds: must be >= 1, got {seeds}")
        seeds = list(range(seeds))
    overrides = data.get("overrides") or {}
    if not isinstance(overrides, dict):
        raise SweepError(f"overrides: expected a mapping, got {overrides!r}")
    axes = data.get("axes") or {}
    if not isinstance(axes, dict):
        raise SweepError(f"axes: expected a mapping of field -> values, got {axes!r}")
    for name, values in axes.items():
        if not isinstance(values, list) or not values:
            raise SweepError(f"axes.{name}: expected a non-empty list of values")
    sweep = Sweep(base=base, seeds=seeds, overrides=overrides, axes=axes)
    for values in itertools.product(*axes.values()):
        point = dict(zip(axes, values))
        try:
            load_scenario(base, yaml.safe_dump(_deep_merge(overrides, _nested(point))),
                          overrides_source="sweep overrides and axes")
        except ScenarioError as e:
            raise SweepError(f"axes {point}: {e}") from None
    return sweep


def run_one(run: dict[str, Any]) -> dict[str, Any]:
    """Run one sweep point (in a worker): build the diagram here, simulate, return a record."""
    from diagrams.simulation import run as simulate

    t0 = time.perf_counter()
    record = {"run_id": run["run_id"], "axes": run["axes"], "seed": run["seed"]}
    try:
        base = Path(run["base"])
        scenario, folder = load_scenario(base, yaml.safe_dump(run["overrides"]), run["seed"])
        scenario.name = scenario.name or base.stem
        summary = simulate(scenario=scenario, base_dir=folder).summary
        record.update(ok=True, summary=summary)
    except ValueError as e:  # a run that cannot be planned or built is a finding, not a crash
        record.update(ok=False, error=" ".join(str(e).split()))
    record["run_wall_time_s"] = time.perf_counter() - t0
    record["worker_pid"] = os.getpid()
    return record


def read_records(path: Path) -> list[dict[str, Any]]:
    """The finished runs in a runs.jsonl file (a torn last line is skipped)."""
    if not path.exists():
        return []
    records = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            records.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return records


def _drop_torn_tail(log: Path) -> None:
    """Cut a crash's half-written last line off the log, so appends start on a fresh line."""
    if not log.exists():
        return
    data = log.read_bytes()
    if data and not data.endswith(b"\n"):
        with open(log, "rb+") as f:
            f.truncate(data.rfind(b"\n") + 1)


def local_executor(workers: int) -> concurrent.futures.Executor:
    """A process pool using the spawn start method."""
    return concurrent.futures.ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("spawn"))


class ProgressBar:
    """A one-line text progress bar on a stream (stderr by default).

    On a terminal it redraws in place; elsewhere (logs, CI) it writes a line at
    each tenth of the work.
    """

    def __init__(self, total: int, stream=None, width: int = 30):
        self.total, self.done, self.width = total, 0, width
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.start = time.perf_counter()
        self._last_tenth = -1
        self._draw()

    def update(self, n: int = 1) -> None:
        self.done += n
        self._draw()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()

    def _draw(self) -> None:
        filled = int(self.width * self.done / self.total) if self.total else self.width
        elapsed = time.perf_counter() - self.start
        text = (f"[{'#' * filled}{'.' * (self.width - filled)}] "
                f"{self.done}/{self.total} runs, {elapsed:.1f} s")
        if self.tty:
            self.stream.write("\r" + text)
        else:
            tenth = int(10 * self.done / self.total) if self.total else 10
            if tenth == self._last_tenth:
                return
            self._last_tenth = tenth
            self.stream.write(text + "\n")
        self.stream.flush()


def run_sweep(sweep: Sweep, out: Path, executor: concurrent.futures.Executor,
              resume: bool = False, progress: bool = True) -> list[dict[str, Any]]:
    """Run every sweep point not yet in ``out/runs.jsonl``; append each as it finishes.

    Returns:
        All records (earlier ones included).
    """
    out.mkdir(parents=True, exist_ok=True)
    log = out / "runs.jsonl"
    if log.exists() and not resume:
        raise SweepError(f"{log} exists: pass --resume to continue it, or choose another --out")
    _drop_torn_tail(log)
    done = {r["run_id"] for r in read_records(log)}
    todo = [r for r in sweep.runs() if r["run_id"] not in done]
    bar = ProgressBar(len(todo)) if progress else None
    with open(log, "a", encoding="utf-8") as f:
        futures = [executor.submit(run_one, r) for r in todo]
        for future in concurrent.futures.as_completed(futures):
            f.write(json.dumps(future.result()) + "\n")
            f.flush()
            os.fsync(f.fileno())
            if bar:
                bar.update()
    if bar:
        bar.close()
    return read_records(log)


def summarise(records: Iterable[dict[str, Any]], axes: dict[str, list[Any]]) -> dict[str, Any]:
    """For each value of each axis: runs, success rate and the metrics' median and spread.

    Success is reaching the goal without collision; a run that failed to build
    counts as a failure. Spread is the interquartile range.
    """
    records = list(records)
    table: dict[str, Any] = {}
    for axis, values in axes.items():
        rows = {}
        for value in values:
            group = [r for r in records if r["axes"].get(axis) == value]
            ok = [r for r in group if r.get("ok")]
            success = [r for r in ok if r["summary"]["reached_goal"]
                       and not r["summary"]["collided"]]
            row = {"runs": len(group),
                   "success_rate": len(success) / len(group) if group else math.nan}
            for key, _ in METRICS:
                data = [r["summary"][key] for r in ok if r["summary"].get(key) is not None]
                if data:
                    q1, med, q3 = np.percentile(data, [25, 50, 75])
                    row[key] = {"median": float(med), "iqr": float(q3 - q1),
                                "min": float(np.min(data)), "max": float(np.max(data))}
                else:
                    row[key] = None
            rows[str(value)] = row
        table[axis] = rows
    return table


def markdown(table: dict[str, Any]) -> str:
    """The summary as Markdown tables, one per axis."""
    lines = []
    for axis, rows in table.items():
        lines += [f"### {axis}", "",
                  "| value | runs | success | time to goal [s] | max cross-track [mm] | "
                  "hull clearance [mm] |", "|---|---:|---:|---:|---:|---:|"]
        for value, row in rows.items():
            def cell(key, scale):
                m = row[key]
                return "-" if m is None else f"{scale * m['median']:.1f} (IQR {scale * m['iqr']:.1f})"
            lines.append(f"| {value} | {row['runs']} | {row['success_rate']:.2f} | "
                         f"{cell('time_to_goal_s', 1)} | {cell('max_cross_track_error_m', 1000)} | "
                         f"{cell('hull_clearance_m', 1000)} |")
        lines.append("")
    return "\n".join(lines)
