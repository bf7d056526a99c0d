#!/usr/bin/env python3
"""Closed-loop runs of two amphisphere trees, compared bit for bit.

    python compare_trees.py TREE_A TREE_B [--only SUBSTR] [--jobs N] [--out DIR]
                            [--python PY] [--list]

Every shipped scenario (TREE_A/scenarios/*.yaml) plus a few hundred variants (seeds,
sensor rates and latencies incl. 0 and one ulp under the period, noise incl. 0 and
huge/tiny, log periods, integrators, currents, controller periods, jets, dwell and
targets missions, planners, initial headings, simulation start times up to 1e6 s, ...)
run in one subprocess per tree (and shard, --jobs): ``sys.path.insert(0, TREE)`` and the
cwd at the tree, checked with each module's ``__file__``. Each case saves

- the SimulationResult's trajectory and waypoints,
- the whole logger (every logged signal, incl. status and mission status),
- the final context's continuous and discrete state,
- the summary (without the wall-clock fields) and the warnings' texts, or the error.

Comparison: arrays by shape and by bytes after canonicalising NaN payloads (so -0.0 and
0.0 differ, NaNs of any payload are equal), summaries field by field (floats by their
bits, NaN equal). The first differing row/column is reported. Exit 0 when every case is
equal, 1 otherwise. Written for issue 13 (b726d33 vs 314da00), reusable for any two trees
with the same Scenario schema (a variant the schema rejects is reported as an error in
both trees and compares equal when the messages do).

The interpreter defaults to TREE_A/.venv/bin/python, else this one (--python).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

WALL_FIELDS = ("wall_time_s", "real_time_factor", "planning_wall_time_s")

W = "scenarios/paper-textbook-water.yaml"
L = "scenarios/paper-experiment-land.yaml"
MW = "scenarios/paper-multitarget-water.yaml"
ML = "scenarios/paper-multitarget-land.yaml"
WC = "scenarios/water-current.yaml"
DR = "scenarios/ndi-dropouts.yaml"
AB = "scenarios/amphibious-beach.yaml"
AI = "scenarios/amphibious-island.yaml"


def _f(v: float) -> str:
    """A float as YAML text that reads back as the same double."""
    return repr(float(v))


def cases(tree: Path) -> list[tuple[str, str, str]]:
    """(name, scenario path relative to the tree, YAML overrides)."""
    out: list[tuple[str, str, str]] = []
    for path in sorted((tree / "scenarios").glob("*.yaml")):
        out.append((path.stem, f"scenarios/{path.name}", ""))

    def add(name, path, text):
        out.append((name, path, text))

    # Seeds.
    for seed in (0, 2, 7, 123, 99991, 2**32 - 1):
        add(f"w_seed{seed}", W, f"{{random_seed: {seed}}}")
    for seed in (3, 11):
        add(f"l_seed{seed}", L, f"{{random_seed: {seed}}}")
        add(f"mw_seed{seed}", MW, f"{{random_seed: {seed}, simulation_duration: 120.0}}")

    # Sensor rates and latencies (the symbolic sensor covers latency < period).
    def ulp_below(x):
        return math.nextafter(x, 0.0)

    rate_lat = []
    for rate in (60.0, 7.0, 59.999, 1000.0, 50.0, 120.0, 33.333, 61.0, 3.0, 240.0, 45.0,
                 100.0, 13.7):
        period = 1.0 / rate
        for label, lat in (("0", 0.0), ("tiny", 1e-300), ("1e-12", 1e-12),
                           ("1e-9", 1e-9), ("half", period / 2),
                           ("pm2e-9", period - 2e-9), ("pm1e-9", period - 1e-9),
                           ("ulp", ulp_below(period)), ("eq", period),
                           ("1.5p", 1.5 * period)):
            rate_lat.append((rate, label, lat))
    for rate, label, lat in rate_lat:
        dur = 20.0 if rate not in (3.0, 7.0) else 40.0
        add(f"w_r{rate:g}_lat{label}", W,
            f"{{simulation_duration: {dur}, planner: {{kind: dijkstra}}, "
            f"sensor: {{kind: ndi, ndi: {{rate: {_f(rate)}, latency: {_f(lat)}}}}}}}")
    for rate, lat in ((60.0, 0.0), (7.0, ulp_below(1 / 7)), (59.999, ulp_below(1 / 59.999)),
                      (1000.0, 0.0005)):
        add(f"l_r{rate:g}_lat{lat:.3g}", L,
            f"{{simulation_duration: 20.0, sensor: {{kind: ndi, ndi: "
            f"{{rate: {_f(rate)}, latency: {_f(lat)}}}}}}}")
    add("w_full_rate59.999", W, "{sensor: {kind: ndi, ndi: {rate: 59.999}}}")
    add("w_full_lat_ulp", W, f"{{sensor: {{kind: ndi, ndi: {{latency: {_f(ulp_below(1/60))}}}}}}}")

    # Noise (incl. 0, tiny and huge).
    for label, pos, head in (("pos0", 0.0, 0.2), ("head0", 0.00015, 0.0), ("both0", 0.0, 0.0),
                             ("tiny", 1e-300, 1e-300), ("denorm", 5e-324, 5e-324),
                             ("big", 0.05, 20.0), ("mm", 1e-3, 0.5), ("huge", 1.0, 90.0)):
        add(f"w_noise_{label}", W,
            f"{{simulation_duration: 30.0, sensor: {{kind: ndi, ndi: "
            f"{{position_rms: {_f(pos)}, heading_rms_deg: {_f(head)}}}}}}}")
    add("l_noise_both0", L, "{sensor: {kind: ndi, ndi: {position_rms: 0.0, heading_rms_deg: 0.0}}}")
    # Signed zeros in the pose: a heading of -0.0 with no heading noise.
    for head in ("-0.0", "0.0", "180.0", "-180.0", "-179.99"):
        add(f"w_head{head}_noise0", W,
            f"{{simulation_duration: 10.0, plant: {{kind: water, initial_heading_deg: {head}}}, "
            f"sensor: {{kind: ndi, ndi: {{position_rms: 0.0, heading_rms_deg: 0.0}}}}}}")
        add(f"w_head{head}", W,
            f"{{simulation_duration: 10.0, plant: {{kind: water, initial_heading_deg: {head}}}}}")

    # Other sensor kinds and the Python sensor's paths (the same in both trees).
    add("w_ideal", W, "{sensor: {kind: ideal}}")
    add("w_ndi_python", W, "{sensor: {kind: ndi-python}}")
    add("w_dropout1e-9", W, "{simulation_duration: 20.0, sensor: {kind: ndi, "
        "ndi: {dropout_probability: 1.0e-9}}}")
    add("w_dropout0.5", W, "{simulation_duration: 30.0, sensor: {kind: ndi, "
        "ndi: {dropout_probability: 0.5}}}")
    add("w_occlusion", W, "{simulation_duration: 30.0, sensor: {kind: ndi, ndi: {occlusion_zones: "
        "[[[0.0, 2.0], [4.0, 2.0], [4.0, 2.5], [0.0, 2.5]]]}}}")
    add("dr_seed9", DR, "{random_seed: 9, simulation_duration: 40.0}")

    # Log periods.
    for lp in (1 / 60, 0.0125, 0.007, 0.1, 0.001, 1 / 3, 0.02 + 1e-12):
        add(f"w_log{lp:.6g}", W, f"{{simulation_duration: 20.0, log_period: {_f(lp)}}}")

    # Integrators.
    def config(scheme, step, error_control=False, accuracy=1e-4, extra=""):
        return (f"{{integration_scheme: {scheme}, max_step_size: {_f(step)}, "
                f"use_error_control: {'true' if error_control else 'false'}, "
                f"accuracy: {_f(accuracy)}{extra}}}")

    for label, cfg in (
            ("rk2_1ms", config("runge_kutta2", 0.001)),
            ("rk2_50ms", config("runge_kutta2", 0.05)),
            ("euler_5ms", config("explicit_euler", 0.005)),
            ("rk3_err", config("runge_kutta3", 0.05, True)),
            ("rk3_err6", config("runge_kutta3", 0.1, True, 1e-6)),
            ("rk5_err", config("runge_kutta5", 0.1, True, 1e-5)),
            ("bs3_err", config("bogacki_shampine3", 0.1, True)),
            ("rk5_fixed", config("runge_kutta5", 0.01)),
            ("semi_euler", config("semi_explicit_euler", 0.005)),
            ("implicit_euler", config("implicit_euler", 0.05, True, 1e-3)),
            ("radau3", config("radau3", 0.05, True, 1e-3)),
            ("publish_each_step", config("runge_kutta2", 1 / 60,
                                         extra=", publish_every_time_step: true"))):
        add(f"w_{label}", W, f"{{simulation_duration: 15.0, simulator_config: {cfg}}}")
        if label in ("euler_5ms", "rk3_err", "rk5_err"):
            add(f"l_{label}", L, f"{{simulation_duration: 15.0, simulator_config: {cfg}}}")
            add(f"wc_{label}", WC, f"{{simulation_duration: 15.0, simulator_config: {cfg}}}")

    # Simulation start times (SimulatorConfig.start_time; the duration is an end time).
    for t0 in (3.3, 0.5 / 60, 7.77, 1 / 60, 1e3 + 1 / 7, 1e6, 123456.789):
        add(f"w_start{t0:.6g}", W,
            f"{{simulation_duration: {_f(t0 + 30.0)}, planner: {{kind: dijkstra}}, "
            f"simulator_config: {{integration_scheme: runge_kutta2, max_step_size: 0.016666666666666666, "
            f"use_error_control: false, start_time: {_f(t0)}}}}}")
    for t0 in (3.3, 1e6):
        add(f"l_start{t0:g}", L,
            f"{{simulation_duration: {_f(t0 + 20.0)}, simulator_config: {{integration_scheme: "
            f"runge_kutta2, max_step_size: 0.016666666666666666, use_error_control: false, "
            f"start_time: {_f(t0)}}}}}")
        add(f"w_start{t0:g}_r7_lat_ulp", W,
            f"{{simulation_duration: {_f(t0 + 20.0)}, sensor: {{kind: ndi, ndi: {{rate: 7.0, "
            f"latency: {_f(ulp_below(1 / 7))}}}}}, simulator_config: {{integration_scheme: "
            f"runge_kutta2, max_step_size: 0.016666666666666666, use_error_control: false, "
            f"start_time: {_f(t0)}}}}}")
        add(f"w_start{t0:g}_rk3", W,
            f"{{simulation_duration: {_f(t0 + 20.0)}, simulator_config: {{integration_scheme: "
            f"runge_kutta3, use_error_control: true, accuracy: 1.0e-4, max_step_size: 0.05, "
            f"start_time: {_f(t0)}}}}}")
    add("ab_start2.5", AB, "{simulation_duration: 42.5, simulator_config: {integration_scheme: runge_kutta3, "
        "use_error_control: true, accuracy: 1.0e-4, max_step_size: 0.016666666666666666, start_time: 2.5}}")

    # Currents.
    for label, text in (
            ("const", "{kind: constant, speed: 0.02, direction_deg: 30.0}"),
            ("const0", "{kind: constant, speed: 0.0, direction_deg: 0.0}"),
            ("strong", "{kind: constant, speed: 0.08, direction_deg: 200.0}"),
            ("sin", "{kind: sinusoidal, speed: 0.02, direction_deg: -45.0, amplitude: 0.5, period: 7.0}"),
            ("sin_fast", "{kind: sinusoidal, speed: 0.03, direction_deg: 90.0, "
                         "amplitude: 1.0, period: 0.7}")):
        add(f"w_cur_{label}", W, f"{{simulation_duration: 40.0, current: {text}}}")
    add("l_cur_const", L, "{current: {kind: constant, speed: 0.02, direction_deg: 30.0}}")
    add("wc_seed8", WC, "{random_seed: 8}")

    # Controller periods and gains (saturating the jets: the allocator's LP step).
    for period in (0.01, 0.05, 1 / 60, 1 / 30, 0.0333, 0.1):
        add(f"w_ctl{period:.5g}", W, f"{{simulation_duration: 30.0, controller: {{kind: los, los: "
            f"{{period: {_f(period)}}}}}}}")
    add("l_ctl0.01", L, "{controller: {kind: los, los: {period: 0.01}}}")
    for label, los in (("kp40", "{velocity_kp: 40.0}"), ("cruise0.3", "{cruise_speed: 0.3}"),
                       ("heading_hi", "{heading_kp: 3.0, heading_kd: 0.05}"),
                       ("lookahead", "{lookahead: 0.4, acceptance_radius: 0.1}"),
                       ("deadreckon", "{max_dead_reckoning: 0.01}"),
                       ("estimator", "{estimator_alpha: 1.0, estimator_beta: 0.9}")):
        add(f"w_los_{label}", W, f"{{simulation_duration: 30.0, controller: {{kind: los, los: {los}}}}}")
    add("dr_deadreckon", DR, "{simulation_duration: 40.0, controller: {kind: los, "
        "los: {max_dead_reckoning: 0.05}}}")

    # Jets (geometries: the allocator's straight-line code, and the general code where a
    # jet does not move mu).
    for label, jets in (
            ("weak", "{max_thrust: 0.05}"), ("strong", "{max_thrust: 2.0}"),
            ("pow2", "{max_thrust: 0.25}"), ("odd_thrust", "{max_thrust: 0.3}"),
            ("toe5", "{toe_angle_deg: 5.0}"), ("toe85", "{toe_angle_deg: 85.0}"),
            ("toe60", "{toe_angle_deg: 60.0}"),
            ("odd", "{max_thrust: 0.3, toe_angle_deg: 15.0, "
                    "position_angles_deg: [30.0, 150.0, 200.0, 340.0]}"),
            ("r50", "{radius: 0.5}"),
            ("degenerate", "{toe_angle_deg: 20.0, position_angles_deg: [45.0, 135.0, 45.00000001, 315.0]}"),
            ("null0", "{position_angles_deg: [45.0, 135.0, 225.0, 135.0]}")):
        add(f"w_jets_{label}", W, f"{{simulation_duration: 30.0, plant: {{kind: water, jets: {jets}}}}}")
    add("l_jets_odd", L, "{plant: {kind: land, jets: {max_thrust: 0.8, toe_angle_deg: 45.0}}}")
    add("l_jets_weak", L, "{plant: {kind: land, jets: {max_thrust: 0.1}}}")

    # Planners.
    for planner in ("dijkstra", "aco", "visibility", "gcs"):
        add(f"w_plan_{planner}", W, f"{{planner: {{kind: {planner}}}}}")
    add("l_plan_gcs", L, "{planner: {kind: gcs}}")

    # Missions: dwell and targets.
    for dwell in (0.0, 0.5, 0.02, 3.3):
        add(f"mw_dwell{dwell:g}", MW, f"{{simulation_duration: 150.0, controller: {{kind: los, los: "
            f"{{dwell_time: {_f(dwell)}}}}}}}")
    add("ml_dwell0", ML, "{simulation_duration: 150.0, controller: {kind: los, los: {dwell_time: 0.0}}}")
    add("mw_targets2", MW, "{simulation_duration: 150.0, "
        "map: {file: ../data/maps/paper-experiment-targets.yaml, "
        "targets: [[1.80, 1.80], [0.25, 0.25]]}}")
    add("mw_targets_dup", MW, "{simulation_duration: 150.0, "
        "map: {file: ../data/maps/paper-experiment-targets.yaml, "
        "targets: [[1.80, 1.80], [1.80, 1.80], [0.25, 0.25]]}}")
    add("mw_lat0_r7", MW, "{simulation_duration: 100.0, sensor: {kind: ndi, ndi: {rate: 7.0, latency: 0.0}}}")
    add("mw_tolerance", MW, "{simulation_duration: 100.0, controller: {kind: los, "
        "los: {target_tolerance: 0.005, dwell_time: 1.0}}}")

    # Amphibious (Python plant; the controller's land/water switch).
    add("ab_seed9", AB, "{random_seed: 9}")
    add("ai_lat0", AI, "{sensor: {kind: ndi, ndi: {latency: 0.0, rate: 50.0}}}")
    add("ab_cur", AB, "{current: {kind: constant, speed: 0.01, direction_deg: 10.0}}")
    add("ab_noise0", AB, "{sensor: {kind: ndi, ndi: {position_rms: 0.0, heading_rms_deg: 0.0}}}")

    # Durations that end mid-run (the final state, not the goal).
    for d in (1e-3, 1 / 60, 0.5, 5.0):
        add(f"w_dur{d:g}", W, f"{{simulation_duration: {_f(d)}}}")

    # Every shipped scenario with three more seeds.
    for path in sorted((tree / "scenarios").glob("*.yaml")):
        for seed in (0, 5, 42):
            add(f"{path.stem}_seed{seed}", f"scenarios/{path.name}", f"{{random_seed: {seed}}}")

    # Random combinations (fixed seed): rate, latency in [0, period), noise, controller
    # and log periods, integrator, start time, current, seed.
    import random

    draw = random.Random(13)
    schemes = ["runge_kutta2", "runge_kutta3", "explicit_euler", "runge_kutta5"]
    for k in range(40):
        rate = draw.choice([draw.uniform(5.0, 200.0), 60.0, 50.0, 59.999, 1000.0])
        period = 1.0 / rate
        lat = draw.choice([0.0, draw.uniform(0.0, period), ulp_below(period), period - 1e-9,
                           draw.uniform(period, 3 * period)])
        pos, head = draw.choice([0.0, 1e-4, 1e-3, 0.02]), draw.choice([0.0, 0.2, 2.0])
        scheme = draw.choice(schemes)
        error_control = scheme in ("runge_kutta3", "runge_kutta5") and draw.random() < 0.7
        step = draw.choice([1 / 60, 0.01, 0.005, 0.03])
        t0 = draw.choice([0.0, 0.0, draw.uniform(0.0, 100.0), draw.uniform(0.0, 1e6)])
        ctl = draw.choice([0.02, 0.02, 1 / 60, draw.uniform(0.01, 0.05)])
        log = draw.choice([0.02, 1 / 60, draw.uniform(0.005, 0.1)])
        current = draw.choice(["{kind: none}", "{kind: constant, speed: 0.02, direction_deg: 45.0}",
                               "{kind: sinusoidal, speed: 0.02, direction_deg: 120.0, "
                               "amplitude: 0.7, period: 5.0}"])
        base = draw.choice([W, W, L, MW, WC])
        planner = draw.choice(["dijkstra", "improved-aco", "visibility"])
        dur = draw.uniform(5.0, 40.0)
        add(f"rand{k:02d}", base,
            f"{{random_seed: {draw.randrange(2**32)}, simulation_duration: {_f(t0 + dur)}, "
            f"log_period: {_f(log)}, planner: {{kind: {planner}}}, current: {current}, "
            f"sensor: {{kind: ndi, ndi: {{rate: {_f(rate)}, latency: {_f(lat)}, "
            f"position_rms: {_f(pos)}, heading_rms_deg: {_f(head)}}}}}, "
            f"controller: {{kind: los, los: {{period: {_f(ctl)}}}}}, "
            f"simulator_config: {{integration_scheme: {scheme}, max_step_size: {_f(step)}, "
            f"use_error_control: {'true' if error_control else 'false'}, accuracy: 1.0e-4, "
            f"start_time: {_f(t0)}}}}}")

    # A user's plant kind that does not report its velocities (NaN): the sensor reads the
    # pose only (registered in the worker by SETUP below).
    add("w_plant_pose_only", W, "{simulation_duration: 10.0, plant: {kind: water-pose-only}}")
    add("w_plant_pose_only_python_sensor", W,
        "{simulation_duration: 10.0, plant: {kind: water-pose-only}, sensor: {kind: ndi-python}}")
    return out


#: Run in each worker before the cases (user kinds that a YAML variant can then select).
SETUP = """
import math as _math
import numpy as _np
from diagrams.registry import register_plant as _register_plant
from systems.water_plant import WaterPlant as _WaterPlant


class _PoseOnlyWaterPlant(_WaterPlant):
    # The water plant reporting NaN velocities (a plant kind that does not know them).
    def state_vector(self, x):
        return _np.concatenate([x[:3], [_math.nan] * 3])


_register_plant("water-pose-only",
                lambda s, b: _PoseOnlyWaterPlant(s.sphere, s.jets, b.start_pose))
"""


# ----------------------------------------------------------------------------- worker

def _worker(tree: Path, out: Path, case_file: Path) -> int:
    tree = tree.resolve()
    sys.path.insert(0, str(tree))
    os.chdir(tree)
    import warnings

    import numpy as np

    import diagrams.simulation as simulation
    import systems.allocation
    import systems.guidance
    import systems.symbolic_ndi_sensor
    import systems.waypoint_controller
    from diagrams.scenario import load_scenario

    for module in (simulation, systems.allocation, systems.guidance,
                   systems.symbolic_ndi_sensor, systems.waypoint_controller):
        if not Path(module.__file__).resolve().is_relative_to(tree):
            print(f"worker: {module.__name__} from {module.__file__}, not {tree}", file=sys.stderr)
            return 3

    record: dict = {}
    make, simulator_class = simulation.MakeSimulationDiagram, simulation.Simulator

    def recording_make(*args, **kwargs):
        # The first build of a case is the one simulated: run() builds the diagram once
        # more for its Graphviz text, and that one has no context.
        built = make(*args, **kwargs)
        record.setdefault("built", built)
        return built

    def recording_simulator(diagram, *args):
        record["simulator"] = simulator_class(diagram, *args)
        return record["simulator"]

    try:
        exec(SETUP, {})
    except Exception as error:  # noqa: BLE001 (a tree without these modules)
        print(f"worker: setup failed: {error}", file=sys.stderr)
    simulation.MakeSimulationDiagram = recording_make
    simulation.Simulator = recording_simulator

    for name, path, text in json.loads(case_file.read_text()):
        record.clear()
        meta: dict = {}
        arrays: dict = {}
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                scenario, base = load_scenario(tree / path, text)
                result = simulation.run(scenario=scenario, base_dir=base)
            meta["summary"] = {k: v for k, v in result.summary.items() if k not in WALL_FIELDS}
            meta["warnings"] = sorted({str(w.message) for w in caught})
            arrays["trajectory"] = np.asarray(result.trajectory, dtype=float)
            arrays["waypoints"] = np.asarray(result.waypoints, dtype=float)
            context = record["simulator"].get_context()
            log = record["built"].logger.FindLog(context)
            arrays["log_times"] = np.asarray(log.sample_times(), dtype=float)
            arrays["log_data"] = np.asarray(log.data(), dtype=float)
            arrays["final_continuous"] = np.asarray(
                context.get_continuous_state_vector().CopyToVector(), dtype=float)
            arrays["final_discrete"] = np.concatenate(
                [np.asarray(context.get_discrete_state(k).get_value(), dtype=float)
                 for k in range(context.num_discrete_state_groups())] or [np.zeros(0)])
            meta["final_time"] = float(context.get_time()).hex()
        except Exception as error:  # noqa: BLE001 (reported and compared)
            meta["error"] = f"{type(error).__name__}: {error}"
        np.savez(out / f"{name}.npz", **arrays)
        (out / f"{name}.json").write_text(json.dumps(meta, default=_json_default))
        print(f"done {name}", file=sys.stderr, flush=True)
    return 0


def _json_default(value):
    try:
        import numpy as np

        if isinstance(value, np.generic):
            return value.item()
        if isinstance(value, np.ndarray):
            return value.tolist()
    except ImportError:
        pass
    return repr(value)


# ----------------------------------------------------------------------------- compare

def _canonical(a):
    import numpy as np

    a = np.array(a, dtype=float, copy=True)
    a[np.isnan(a)] = np.nan
    return a


def _first_diff(a, b) -> str:
    """'' when equal (bits, NaN-equal); else where and how they first differ."""
    import numpy as np

    if a.shape != b.shape:
        rows = min(len(a), len(b)) if a.ndim and b.ndim else 0
        prefix = ""
        if a.ndim == b.ndim and a.ndim >= 1 and a.shape[1:] == b.shape[1:] and rows:
            inner = _first_diff(a[:rows], b[:rows])
            prefix = f"; common {rows} rows: {inner or 'equal'}"
        return f"shape {a.shape} vs {b.shape}{prefix}"
    ca, cb = _canonical(a), _canonical(b)
    if ca.tobytes() == cb.tobytes():
        return ""
    bits_a, bits_b = ca.view(np.uint64), cb.view(np.uint64)
    where = np.argwhere(bits_a != bits_b)
    index = tuple(int(i) for i in where[0])
    va, vb = ca[index], cb[index]
    kind = "signed zeros only" if np.array_equal(ca, cb, equal_nan=True) else "value"
    return (f"{kind}: {len(where)} entries differ, first at {index}: {va!r} vs {vb!r}"
            f" (|diff| max {np.nanmax(np.abs(ca - cb)):.3g})")


def _same(x, y) -> bool:
    if isinstance(x, float) and isinstance(y, float):
        if math.isnan(x) and math.isnan(y):
            return True
        return x.hex() == y.hex()
    if isinstance(x, (list, tuple)) and isinstance(y, (list, tuple)):
        return len(x) == len(y) and all(_same(a, b) for a, b in zip(x, y))
    if isinstance(x, dict) and isinstance(y, dict):
        return x.keys() == y.keys() and all(_same(x[k], y[k]) for k in x)
    return type(x) is type(y) and x == y


def compare_case(dir_a: Path, dir_b: Path, name: str) -> tuple[bool, str]:
    import numpy as np

    try:
        ma = json.loads((dir_a / f"{name}.json").read_text())
        mb = json.loads((dir_b / f"{name}.json").read_text())
    except FileNotFoundError:
        return False, "MISSING (worker died?)"
    if "error" in ma or "error" in mb:
        if ma.get("error") == mb.get("error"):
            return True, f"same error: {ma['error'][:90]}"
        return False, f"errors differ: A {ma.get('error')!r} B {mb.get('error')!r}"
    problems = []
    with np.load(dir_a / f"{name}.npz") as za, np.load(dir_b / f"{name}.npz") as zb:
        for key in ("trajectory", "log_times", "log_data", "waypoints", "final_continuous",
                    "final_discrete"):
            if key not in za or key not in zb:
                problems.append(f"{key} missing")
                continue
            where = _first_diff(za[key], zb[key])
            if where:
                if key == "trajectory" and za[key].ndim == 2:
                    where += f" [row {_row(za[key], zb[key])}]"
                problems.append(f"{key}: {where}")
        rows = len(za["trajectory"])
    sa, sb = ma["summary"], mb["summary"]
    fields = [k for k in sorted(set(sa) | set(sb)) if not _same(sa.get(k), sb.get(k))]
    if fields:
        problems.append("summary: " + ", ".join(f"{k} {sa.get(k)!r} vs {sb.get(k)!r}"
                                                for k in fields[:4]))
    if ma["warnings"] != mb["warnings"]:
        problems.append(f"warnings differ: {ma['warnings']} vs {mb['warnings']}")
    if ma.get("final_time") != mb.get("final_time"):
        problems.append(f"final time {ma.get('final_time')} vs {mb.get('final_time')}")
    if problems:
        return False, "; ".join(problems)
    return True, (f"equal: {rows} rows, t_end {float.fromhex(ma['final_time']):.6g} s, "
                  f"goal {sa.get('reached_goal')}")


def _row(a, b) -> str:
    """The time and column names of the trajectory's first differing entry."""
    import numpy as np

    columns = ["t", "x", "y", "psi", "u", "v", "r", "mx", "my", "mpsi", "valid",
               "T1", "T2", "T3", "T4", "mode"]
    rows = min(len(a), len(b))
    ca, cb = _canonical(a[:rows]), _canonical(b[:rows])
    bad = np.argwhere(ca.view(np.uint64) != cb.view(np.uint64))
    if not len(bad):
        return f"first {rows} rows equal"
    r, c = (int(v) for v in bad[0])
    name = columns[c] if c < len(columns) else str(c)
    return f"{r} (t = {a[r, 0]!r}), column {c} ({name})"


# ----------------------------------------------------------------------------- main

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("tree_a", type=Path)
    ap.add_argument("tree_b", type=Path)
    ap.add_argument("--only", default="", help="run the cases whose name contains this")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes per tree")
    ap.add_argument("--out", type=Path, default=None, help="keep the dumps here")
    ap.add_argument("--python", default=None, help="interpreter for the workers")
    ap.add_argument("--list", action="store_true", help="print the cases and stop")
    ap.add_argument("--worker", nargs=3, metavar=("TREE", "OUT", "CASES"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        tree, out, case_file = (Path(v) for v in args.worker)
        return _worker(tree, out, case_file)

    tree_a, tree_b = args.tree_a.resolve(), args.tree_b.resolve()
    for tree in (tree_a, tree_b):
        if not (tree / "scenarios").is_dir():
            print(f"compare_trees: {tree} has no scenarios/ folder", file=sys.stderr)
            return 2
    selected = [c for c in cases(tree_a) if args.only in c[0]]
    names = [c[0] for c in selected]
    if len(set(names)) != len(names):
        print("compare_trees: duplicate case names", file=sys.stderr)
        return 2
    if args.list:
        for name, path, text in selected:
            print(f"{name:28s} {path} {text}")
        return 0
    python = args.python or (str(tree_a / ".venv/bin/python")
                             if (tree_a / ".venv/bin/python").exists() else sys.executable)
    work = args.out or Path(tempfile.mkdtemp(prefix="compare_trees_"))
    work.mkdir(parents=True, exist_ok=True)
    jobs = max(1, args.jobs)
    shards = [selected[k::jobs] for k in range(jobs)]
    processes = []
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", PYTHONHASHSEED="0")
    env.pop("PYTHONPATH", None)
    for label, tree in (("A", tree_a), ("B", tree_b)):
        out = work / label
        out.mkdir(exist_ok=True)
        for k, shard in enumerate(shards):
            if not shard:
                continue
            case_file = work / f"cases_{label}{k}.json"
            case_file.write_text(json.dumps(shard))
            log = open(work / f"worker_{label}{k}.log", "w")
            processes.append((subprocess.Popen(
                [python, str(Path(__file__).resolve()), str(tree), str(tree), "--worker",
                 str(tree), str(out), str(case_file)], cwd=tree, env=env, stdout=log,
                stderr=subprocess.STDOUT), log))
    failed_workers = 0
    for process, log in processes:
        if process.wait() != 0:
            failed_workers += 1
        log.close()
    equal = 0
    lines = []
    for name in names:
        ok, text = compare_case(work / "A", work / "B", name)
        equal += ok
        lines.append(f"{'  ' if ok else '!!'} {name:28s} {text}")
    print("\n".join(lines))
    print(f"\nA = {tree_a}\nB = {tree_b}\n{equal} of {len(names)} cases equal bit for bit "
          f"(NaN-equal, signed zeros compared); dumps in {work}"
          + (f"; {failed_workers} worker(s) failed, see {work}/worker_*.log" if failed_workers
             else ""))
    return 0 if equal == len(names) and not failed_workers else 1


if __name__ == "__main__":
    sys.exit(main())
