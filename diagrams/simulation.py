"""The closed-loop diagram and its run: planner -> controller -> plant -> sensor -> controller.

``MakeSimulationDiagram(scenario)`` builds the diagram; ``run(scenario=...)``
simulates it and returns the logs and a summary; ``write_outputs`` writes the
files of ``scripts/run_scenario.py``.

::

    planner_seed -> planner --waypoints--> controller --jet_thrusts--> plant --state--> sensor
                                               ^                         ^               |
                                               +--measured_pose, valid---+---------------+
                                                                      current (optional)
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import Diagram, DiagramBuilder, EventStatus
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LogVectorOutput,
    Multiplexer,
    RandomSource,
)
from shapely.geometry import Polygon, box

from diagrams import registry
from diagrams.scenario import Scenario, ScenarioError, footprint_map, resolve_map, validate
from planning.io import atomic_write, atomic_write_json, atomic_write_text
from planning.maps import MapSpec
from systems.guidance import cross_track_distance
from systems.inlined import InlinedSubsystem

TRAJECTORY_COLUMNS = ("t", "x", "y", "psi", "u", "v", "r", "x_meas", "y_meas", "psi_meas",
                      "valid", "jet_1", "jet_2", "jet_3", "jet_4", "mode")
#: Units of TRAJECTORY_COLUMNS ("1": 0/1 flag; mode: 0 land, 1 water).
TRAJECTORY_UNITS = ("s", "m", "m", "rad", "m_per_s", "m_per_s", "rad_per_s", "m", "m", "rad",
                    "1", "N", "N", "N", "N", "1")
#: The header of trajectory.csv: each column name with its unit ("valid" has none).
CSV_COLUMNS = tuple(name if unit == "1" else f"{name}_{unit}"
                    for name, unit in zip(TRAJECTORY_COLUMNS, TRAJECTORY_UNITS))


@dataclasses.dataclass
class SimulationDiagram:
    """A built diagram with handles on its subsystems and its logger.

    ``logger`` records every signal at ``log_period``; ``log_layout`` names the rows
    of its data: state, measured_pose, measurement_valid, jet_thrusts, status.
    """

    diagram: Diagram
    scenario: Scenario  # a copy: the caller may change theirs (run's built= compares)
    map: MapSpec  # the map of the scenario, its robot_radius raised to the hull's if planned so
    systems: dict[str, Any]
    logger: Any
    log_layout: dict[str, slice]
    # The scenario's map as resolved (before the hull's radius): what run(built=...)
    # compares, since ``map`` follows from it and the scenario.
    source_map: MapSpec | None = None

    @property
    def loggers(self) -> dict[str, "SignalLogger"]:
        """One log per signal (``loggers["state"].FindLog(context)``), views of ``logger``."""
        return {name: SignalLogger(self.logger, rows) for name, rows in self.log_layout.items()}


@dataclasses.dataclass
class SignalLogger:
    """One signal's rows of the diagram's logger, with a VectorLogSink's read methods."""

    logger: Any
    rows: slice

    def FindLog(self, context) -> "SignalLog":  # noqa: N802 (Drake's name)
        return SignalLog(self.logger.FindLog(context), self.rows)


@dataclasses.dataclass
class SignalLog:
    """A VectorLog's rows of one signal: ``sample_times()``, ``data()``, ``num_samples()``."""

    log: Any
    rows: slice

    def sample_times(self) -> np.ndarray:
        return self.log.sample_times()

    def data(self) -> np.ndarray:
        return self.log.data()[self.rows]

    def num_samples(self) -> int:
        return self.log.num_samples()


def MakeSimulationDiagram(scenario: Scenario, base_dir: Path | None = None,
                          meshcat=None, inline: bool = True) -> SimulationDiagram:
    """Build the closed-loop diagram of a scenario.

    Each slot (planner, plant, sensor, controller, current) is filled from its
    registry in :mod:`diagrams.registry` by the section's ``kind``. The scenario
    is validated first, so kinds and values changed in Python are checked too.

    Args:
        scenario: from :func:`diagrams.scenario.load_scenario`, or built or changed in Python.
        base_dir: folder for a relative ``map.file``; default the working folder.
        meshcat: a ``pydrake.geometry.Meshcat`` for the live view (``--meshcat``), or None:
            then the diagram has no Meshcat work (replays are written from the logs).
        inline: the built-in symbolic plants and sensor as their leaf systems in this
            diagram (``plant/dynamics``, ``sensor/held``, ...; ``systems["plant"]`` is
            then a :class:`systems.inlined.InlinedSubsystem`), which makes a run about
            6 % cheaper for Drake; False nests each in a Diagram of its own (a subsystem
            named ``plant``). The same values either way.

    Raises:
        ValueError: for a bad map, kind or parameter (MapError, ScenarioError, ...).
    """
    s = validate(scenario)
    source_map = resolved_map(s, base_dir)
    spec = footprint_map(source_map, s.plant.sphere.radius, s.planner.plan_for_hull)
    builder = DiagramBuilder()
    build = registry.BuildContext(s, spec, builder, inline=inline)
    systems: dict[str, Any] = {}

    def add(name: str, system):
        if isinstance(system, InlinedSubsystem):  # its leaves are in the builder already
            systems[name] = system
            return system
        system.set_name(name)
        systems[name] = builder.AddSystem(system)
        return system

    def add_slot(slot: str, section):
        system = registry.make(slot, section, build)
        if system is not None:
            add(slot, system)
            registry.connect_random_feeds(build, add)
        return system

    # 1. The planner, seeded through a uniform random source.
    planner = add_slot("planner", s.planner)
    if planner.HasInputPort("seed_draw"):
        seed_source = add("planner_seed", RandomSource(RandomDistribution.kUniform, 1,
                                                       s.simulation_duration + 1.0))
        builder.Connect(seed_source.get_output_port(0), planner.GetInputPort("seed_draw"))

    # 2. The plant at the start (heading set in run()), and the current if any.
    plant = add_slot("plant", s.plant)
    current = add_slot("current", s.current)
    if current is not None:
        if not plant.HasInputPort("current"):
            raise ScenarioError(f"current.kind {s.current.kind!r}: plant.kind "
                                f"{s.plant.kind!r} has no current input port")
        builder.Connect(current.GetOutputPort("velocity"), plant.GetInputPort("current"))
        if current.HasOutputPort("acceleration") and plant.HasInputPort("current_acceleration"):
            builder.Connect(current.GetOutputPort("acceleration"),
                            plant.GetInputPort("current_acceleration"))
        if s.plant.kind == "land":
            warnings.warn(f"scenario {s.name or '(unnamed)'}: current.kind is {s.current.kind!r} "
                          "but the land plant ignores the water current", stacklevel=2)
    # A steady current: zero into the current ports left open, for a plant that needs
    # them connected (a symbolic one, or any plant kind that does not say otherwise:
    # REQUIRES_CURRENT_INPUTS defaults to True). Our Python plants (PlanarPlant: False)
    # test their optional ports and use zeros themselves, without evaluating a source.
    for name, source in (("current", "still_water"), ("current_acceleration", "steady_current")):
        if getattr(plant, "REQUIRES_CURRENT_INPUTS", True) and plant.HasInputPort(name) \
                and not builder.IsConnectedOrExported(plant.GetInputPort(name)):
            zero = add(source, ConstantVectorSource(np.zeros(plant.GetInputPort(name).size())))
            builder.Connect(zero.get_output_port(0), plant.GetInputPort(name))

    # 3. The sensor measures the plant.
    sensor = add_slot("sensor", s.sensor)
    builder.Connect(plant.GetOutputPort("state"), sensor.GetInputPort("state"))

    # 4. The controller closes the loop.
    controller = add_slot("controller", s.controller)
    builder.Connect(planner.GetOutputPort("waypoints"), controller.GetInputPort("waypoints"))
    if planner.HasOutputPort("target_flags") and controller.HasInputPort("target_flags"):
        builder.Connect(planner.GetOutputPort("target_flags"),
                        controller.GetInputPort("target_flags"))
    for name in ("measured_pose", "measurement_valid"):
        builder.Connect(sensor.GetOutputPort(name), controller.GetInputPort(name))
    builder.Connect(controller.GetOutputPort("jet_thrusts"), plant.GetInputPort("jet_thrusts"))
    if plant.HasOutputPort("mode") and controller.HasInputPort("mode"):
        builder.Connect(plant.GetOutputPort("mode"), controller.GetInputPort("mode"))

    # 5. One logger of every signal through a Mux: one logging event per sample, not five.
    signals = (("state", plant.GetOutputPort("state")),
               ("measured_pose", sensor.GetOutputPort("measured_pose")),
               ("measurement_valid", sensor.GetOutputPort("measurement_valid")),
               ("jet_thrusts", controller.GetOutputPort("jet_thrusts")),
               ("status", controller.GetOutputPort("status")),
               *((("mode", plant.GetOutputPort("mode")),) if plant.HasOutputPort("mode")
                 else ()),
               *((("mission_status", controller.GetOutputPort("mission_status")),)
                 if controller.HasOutputPort("mission_status") else ()))  # targets, dwell
    mux = add("log_signals", Multiplexer([port.size() for _, port in signals]))
    layout, start = {}, 0
    for k, (name, port) in enumerate(signals):
        builder.Connect(port, mux.get_input_port(k))
        layout[name] = slice(start, start + port.size())
        start += port.size()
    logger = LogVectorOutput(mux.get_output_port(0), builder, s.log_period)
    logger.set_name("log")

    if meshcat is not None:  # 6. The live view, only when asked for.
        from diagrams.replay import live_view

        view = add("live_view", live_view(meshcat, spec, s))
        builder.Connect(plant.GetOutputPort("state"), view.get_state_input_port())
        builder.Connect(controller.GetOutputPort("jet_thrusts"), view.get_jet_thrusts_input_port())
        builder.Connect(planner.GetOutputPort("waypoints"), view.get_waypoints_input_port())

    diagram = builder.Build()
    diagram.set_name("amphisphere")
    return SimulationDiagram(diagram, copy.deepcopy(s), spec, systems, logger, layout,
                             source_map)


@dataclasses.dataclass
class SimulationResult:
    """Logs and summary of one run. Arrays have one row per log sample."""

    trajectory: np.ndarray  # columns TRAJECTORY_COLUMNS
    waypoints: np.ndarray  # planned N x 2 path [m]
    summary: dict[str, Any]
    graphviz: str  # the diagram in Graphviz dot ("" from run(graphviz=False))
    map: MapSpec
    scenario: Scenario | None = None  # the scenario that was run
    # One bool per waypoint: True at a mission's targets (the planner's target_flags);
    # None when not known (a result built by hand: readers fall back to map.targets).
    target_flags: np.ndarray | None = None


def resolved_map(s: Scenario, base_dir: Path | None) -> MapSpec:
    """The scenario's map (a relative map.file from ``base_dir``, default the working
    folder), before the hull's radius: a map file is parsed once per content."""
    return resolve_map(s.map, Path.cwd() if base_dir is None else base_dir)


def check_reusable(built: SimulationDiagram, scenario: Scenario, meshcat=None,
                   base_dir: Path | None = None) -> None:
    """Raise ValueError unless ``built`` may run ``scenario`` (see :func:`run`'s ``built``)."""
    if meshcat is not None or "live_view" in built.systems:
        raise ValueError("run(built=...): a diagram built beforehand has no live view; "
                         "pass meshcat without built")
    if not registry.builtin_kinds(scenario):
        raise ValueError("run(built=...): a diagram is reused only for built-in kinds (a "
                         "registered kind's factory may read random_seed at build time)")
    if not _same_but_seed(built.scenario, scenario):
        raise ValueError("run(built=...): the diagram was built for another scenario (they "
                         "may differ in random_seed only)")
    if resolved_map(scenario, base_dir) != built.source_map:  # (the footprint follows)
        raise ValueError("run(built=...): the diagram was built on another map (map.file "
                         f"{scenario.map.file!r} from another base_dir, or edited since)")


def _same_but_seed(a: Scenario, b: Scenario) -> bool:
    """Whether two scenarios are equal in every field but ``random_seed`` (pydrake's
    SimulatorConfig compares by identity, so by its fields here)."""
    def config(c):
        return tuple(getattr(c, f.name) for f in type(c).__fields__)

    return config(a.simulator_config) == config(b.simulator_config) and dataclasses.replace(
        a, random_seed=0, simulator_config=None) == dataclasses.replace(
        b, random_seed=0, simulator_config=None)


def eval_output(port, root_context) -> np.ndarray:
    """An output port's value, evaluated in the context of the system that owns it (a
    slot's port may belong to a leaf of an inlined subsystem, not to the slot's handle)."""
    return port.Eval(port.get_system().GetMyContextFromRoot(root_context))


def signed_clearance(spec: MapSpec, xy: np.ndarray, radius: float) -> np.ndarray:
    """Distance [m] from each disc of ``radius`` [m] at xy (K x 2) to the nearest real obstacle
    or wall; negative when they overlap (by the depth of the overlap)."""
    return signed_clearances(spec, xy, (radius,))[0]


def signed_clearances(spec: MapSpec, xy: np.ndarray, radii) -> list[np.ndarray]:
    """:func:`signed_clearance` for several radii [m] from one pass over the obstacles
    (prepared polygons, ``contains_xy``: the same values as one call per radius).

    The distances to the walls and to the obstacles' boundaries are GEOS's, computed by
    :func:`ring_distance` in numpy (the same floats as ``shapely.distance``, about five
    times faster for a run's 2,000 logged points)."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    x, y = xy[:, 0], xy[:, 1]
    workspace = box(*spec.bounds)
    d = ring_distance(np.asarray(workspace.exterior.coords), x, y)
    d = np.where(shapely.contains_xy(workspace, x, y), d, -d)
    for vertices in spec.obstacles:
        polygon = Polygon(vertices)
        shapely.prepare(polygon)
        e = ring_distance(np.asarray(polygon.exterior.coords), x, y)
        e = np.where(shapely.contains_xy(polygon, x, y), -e, e)
        d = np.minimum(d, e)
    return [d - radius for radius in radii]


def ring_distance(ring: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Distance [m] from each point (x, y) to the polyline ``ring`` (N x 2 vertices, a
    closed ring repeating its first), as ``shapely.distance(LineString(ring), points)``
    gives it, to the last bit.

    GEOS (``DistanceOp`` for a line and a point) takes the smallest of
    ``Distance::pointToSegment`` over the segments in order, keeping a value only when
    it is smaller (so a NaN never replaces one; a NaN point gets inf). This is that
    loop, vectorised over the points, with each arithmetic operation GEOS does, in its
    order: r = ((p - A) . (B - A)) / |B - A|^2; |p - A| for r <= 0, |p - B| for r >= 1,
    else |s| |B - A| with s = ((A.y - p.y)(B.x - A.x) - (A.x - p.x)(B.y - A.y)) /
    |B - A|^2, and |p - A| for a segment of one point (A == B). Each |.| is
    sqrt(dx dx + dy dy). ``tests/diagrams/test_clearance.py`` checks it against
    shapely on hostile points (on the segments, at the vertices, NaN, inf, 1e-9 and
    1e9 m scales)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    best = np.full(x.shape, np.inf)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for (ax, ay), (bx, by) in zip(ring[:-1].tolist(), ring[1:].tolist()):
            px, py = x - ax, y - ay  # p - A
            to_a = np.sqrt(px * px + py * py)
            if ax == bx and ay == by:
                dist = to_a
            else:
                ex, ey = bx - ax, by - ay
                length2 = ex * ex + ey * ey
                r = (px * ex + py * ey) / length2
                qx, qy = x - bx, y - by
                to_b = np.sqrt(qx * qx + qy * qy)
                s = ((ay - y) * ex - (ax - x) * ey) / length2
                dist = np.where(r <= 0.0, to_a, np.where(r >= 1.0, to_b,
                                                         np.abs(s) * math.sqrt(length2)))
            best = np.where(dist < best, dist, best)
    return best


def run(*, scenario: Scenario, base_dir: Path | None = None, meshcat=None,
        graphviz: bool = True, inline: bool = True,
        built: SimulationDiagram | None = None) -> SimulationResult:
    """Build and simulate a scenario until the goal is reached or the duration ends.

    ``meshcat``: show the run live there (see :func:`MakeSimulationDiagram`).
    ``graphviz``: False leaves ``SimulationResult.graphviz`` empty (a sweep, which keeps
    only summaries, saves the 2-4 ms of Drake's GetGraphvizString a run). The text shows
    the nested form (``plant``, ``sensor`` as boxes, built once more for it, without the
    live view), which has the same systems and connections as the inlined diagram run.
    ``inline``: see :func:`MakeSimulationDiagram` (the same results either way).
    ``built``: a diagram to run instead of building one (a sweep's worker runs one per
    sweep point for all its seeds: about 4.5 ms a run): made by
    :func:`MakeSimulationDiagram` with this ``base_dir`` and ``inline``, without a live
    view, for a scenario equal to this one but for ``random_seed``, of built-in kinds
    only (:func:`diagrams.registry.builtin_kinds`: a kind's factory could read the seed).
    Every run gets a fresh context seeded from its own ``random_seed``, so the results
    are those of a fresh build, to the bit (tests/diagrams/test_diagram_reuse.py).

    Raises:
        ValueError: ``built`` made for another scenario or map, with a live view, or with
            kinds that are not built in.
    """
    # Build the diagram and a context seeded from the scenario's one seed.
    if built is None:
        built = MakeSimulationDiagram(scenario, base_dir, meshcat, inline)
    else:
        check_reusable(built, scenario, meshcat, base_dir)
    diagram, s = built.diagram, scenario
    simulator = Simulator(diagram)
    ApplySimulatorConfig(s.simulator_config, simulator)
    context = simulator.get_mutable_context()
    if s.simulator_config.use_error_control:  # witness functions isolate to this accuracy
        context.SetAccuracy(s.simulator_config.accuracy)
    diagram.SetRandomContext(context, RandomGenerator(s.random_seed))

    # Plan (the planner's initialisation event), then face the first waypoint.
    t0 = time.perf_counter()
    simulator.Initialize()
    planning_wall = time.perf_counter() - t0
    planner, plant, controller = (built.systems[k] for k in ("planner", "plant", "controller"))
    plan_result = planner.get_plan(planner.GetMyContextFromRoot(context))
    waypoints = np.asarray(plan_result.path)
    if s.plant.initial_heading_deg is not None:
        heading = math.radians(s.plant.initial_heading_deg)
    else:
        d = waypoints[1] - waypoints[0]
        heading = math.atan2(d[1], d[0])
    plant.set_pose(plant.GetMyMutableContextFromRoot(context),
                   (waypoints[0][0], waypoints[0][1], heading))
    built.logger.FindMutableLog(context).Clear()  # restart the log from the pose just set
    diagram.ForcedPublish(context)

    # Stop once the controller reports the goal reached. Our controller's own event
    # stops the simulator (STOPS_AT_GOAL); another kind is watched by a monitor every step.
    # Each port in the context of the system that owns it (an inlined controller's status
    # may come from a leaf other than the one holding its state).
    status_port = controller.GetOutputPort("status")
    status_context = status_port.get_system().GetMyContextFromRoot(context)

    def monitor(root_context):
        if status_port.Eval(status_context)[1] > 0.5:
            return EventStatus.ReachedTermination(diagram, "goal reached")
        return EventStatus.DidNothing()

    if not getattr(controller, "STOPS_AT_GOAL", False):
        simulator.set_monitor(monitor)
    t1 = time.perf_counter()
    simulator.AdvanceTo(s.simulation_duration)
    wall = time.perf_counter() - t1
    sim_time = context.get_time()

    log = built.logger.FindLog(context)
    t = log.sample_times()
    data, layout = log.data(), built.log_layout
    state, measured, valid, thrusts, status = (
        data[layout[k]].T for k in ("state", "measured_pose", "measurement_valid", "jet_thrusts",
                                    "status"))
    mode = (data[layout["mode"]][0] if "mode" in layout
            else np.full(len(t), np.nan))  # 0 land, 1 water; NaN for a plant without a mode port
    trajectory = np.column_stack([t, state, measured, valid, thrusts, mode])
    # Before the first delivered sample there is no measurement: NaN, not the sensor's zeros.
    first_valid = np.flatnonzero(valid[:, 0] > 0.5)
    trajectory[:first_valid[0] if len(first_valid) else len(t), 7:10] = np.nan

    spec = built.map
    xy = state[:, :2]
    final_xy = eval_output(plant.GetOutputPort("state"), context)[:2]
    reached = bool(status_port.Eval(status_context)[1] > 0.5)
    # A mission's targets, from the planner's flags and the controller's count.
    target_waypoints = list(getattr(plan_result, "target_waypoints", None) or [])
    flags = np.zeros(len(waypoints), dtype=bool)
    flags[target_waypoints] = True
    arrivals: list[float | None] = [None] * len(target_waypoints)
    targets_reached = 0
    if "mission_status" in layout:
        counts = data[layout["mission_status"]][0]
        for k in range(len(target_waypoints)):
            rows = np.nonzero(counts >= k + 1)[0]
            arrivals[k] = float(t[rows[0]]) if len(rows) else None
        targets_reached = int(eval_output(controller.GetOutputPort("mission_status"),
                                          context)[0])
    reached = reached and targets_reached == len(target_waypoints)
    reached_rows = np.nonzero(status[:, 1] > 0.5)[0]
    time_to_goal = (float(t[reached_rows[0]]) if len(reached_rows) else sim_time) if reached \
        else None
    path_xy = np.vstack([xy, final_xy])
    clearance, hull = signed_clearances(spec, path_xy, (spec.robot_radius, s.plant.sphere.radius))
    hull_clearance = float(np.min(hull))
    cross_track = cross_track_distance(waypoints, xy)
    # Saturation: the share of controller ticks (log samples up to the goal) in which a
    # commanded jet is at T_max.
    t_max = s.plant.jets.max_thrust
    until = t <= (time_to_goal if time_to_goal is not None else math.inf)
    saturated = np.max(thrusts[until], axis=1) >= t_max * (1.0 - 1e-9) if until.any() \
        else np.zeros(0, bool)
    lost_longest, lost_at_end = tracking_gaps(valid[:, 0] > 0.5, s.log_period)
    reason = None
    if not reached:
        max_dr = s.controller.los.max_dead_reckoning
        if lost_at_end > max_dr:
            reason = (f"tracking lost: no valid sample for the last {lost_at_end:.1f} s (the "
                      f"controller holds after {max_dr:g} s of dead reckoning)")
        elif lost_longest > max_dr:
            reason = (f"time limit reached; tracking was lost for up to {lost_longest:.1f} s "
                      f"(the controller holds after {max_dr:g} s of dead reckoning)")
        else:
            reason = "time limit reached"
    summary = {
        "scenario": s.name,
        "reached_goal": reached,
        "not_reached_reason": reason,
        "targets_reached": targets_reached,
        "target_arrival_times_s": arrivals,
        "mission_order": list(getattr(plan_result, "order", None) or []),
        "time_to_goal_s": time_to_goal,
        "final_position_error_m": float(np.hypot(*(final_xy - np.asarray(spec.goal)))),
        "min_clearance_m": float(np.min(clearance)),
        "hull_clearance_m": hull_clearance,
        "collided": bool(hull_clearance < 0),
        "planned_length_m": float(plan_result.length),
        "travelled_length_m": float(np.sum(np.linalg.norm(np.diff(
            np.vstack([xy, final_xy]), axis=0), axis=1))),
        "max_cross_track_error_m": float(np.max(cross_track)),
        "jet_saturation_fraction": float(np.mean(saturated)) if saturated.size else 0.0,
        "tracking_lost_s": lost_longest,
        "planned_travel_time_s": float(getattr(plan_result, "travel_time_s", math.nan)),
        "planned_crossings": int(getattr(plan_result, "crossings", 0)),
        **_terrain_summary(t, mode, plant, plant.GetMyContextFromRoot(context), time_to_goal),
        "sim_time_s": float(sim_time),
        "wall_time_s": float(wall),
        "real_time_factor": float(sim_time / wall) if wall > 0 else math.inf,
        "planning_wall_time_s": float(planning_wall),
        "planner": s.planner.kind,
        "plant": s.plant.kind,
        "sensor": s.sensor.kind,
        "controller": s.controller.kind,
        "current": s.current.kind,
        "seed": s.random_seed,
        "planner_seed": (planner.seed(planner.GetMyContextFromRoot(context))
                         if callable(getattr(planner, "seed", None)) else None),
        "dropout_fraction": float(1.0 - np.mean(valid)) if len(valid) else 0.0,
    }
    return SimulationResult(trajectory, waypoints, summary,
                            _graphviz(built, scenario, base_dir, inline) if graphviz else "",
                            spec, s,
                            flags)


def _graphviz(built: SimulationDiagram, scenario: Scenario, base_dir: Path | None,
              inline: bool) -> str:
    """Graphviz dot of the diagram, in its nested form: an inlined diagram's leaves
    (``plant/dynamics``, ``sensor/held``, ...) read as an architecture figure only
    grouped by subsystem, so the nested diagram is built for the text."""
    if not inline:
        return built.diagram.GetGraphvizString()
    return MakeSimulationDiagram(scenario, base_dir, None, inline=False).diagram \
        .GetGraphvizString()


def _terrain_summary(t: np.ndarray, mode: np.ndarray, plant, plant_context,
                     time_to_goal: float | None) -> dict[str, Any]:
    """Crossings and the time spent on land and in water (until the goal, or the end) [s]."""
    end = time_to_goal if time_to_goal is not None else (float(t[-1]) if len(t) else 0.0)
    if callable(getattr(plant, "crossings", None)):
        crossings = plant.crossings(plant_context)
    else:
        known = mode[np.isfinite(mode)]
        crossings = int(np.count_nonzero(np.diff(known))) if len(known) else 0
    if len(t) < 2 or not np.all(np.isfinite(mode)):
        return {"crossings": crossings, "time_on_land_s": None, "time_in_water_s": None}
    # Each log sample's mode holds until the next sample.
    dt = np.diff(np.minimum(np.append(t, end), end))
    wet = mode > 0.5
    return {"crossings": int(crossings),
            "time_on_land_s": float(np.sum(dt[~wet])),
            "time_in_water_s": float(np.sum(dt[wet]))}


def tracking_gaps(valid: np.ndarray, period: float) -> tuple[float, float]:
    """(longest run of log samples without a valid measurement, the run at the end of the
    log), each as a duration: samples x the log period [s]."""
    lost = ~np.asarray(valid, dtype=bool).reshape(-1)
    if not lost.any():
        return 0 * period, 0 * period
    # The runs of lost samples: from each rise of `lost` to its next fall (one pass in
    # numpy: a run's 2,000 samples took 1.4 ms in a Python loop, issue 13).
    edges = np.diff(np.concatenate([[0], lost.view(np.int8), [0]]))
    runs = np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)
    return int(runs.max()) * period, (int(runs[-1]) if lost[-1] else 0) * period


def summary_line(summary: dict[str, Any]) -> str:
    """One line for a person: outcome, times, lengths, errors."""
    outcome = "reached goal" if summary["reached_goal"] else \
        f"DID NOT reach goal ({summary.get('not_reached_reason')})"
    if summary["collided"]:
        outcome += ", COLLIDED"
    ttg = summary["time_to_goal_s"]
    if summary.get("target_arrival_times_s"):
        outcome += (f" after {summary['targets_reached']} of "
                    f"{len(summary['target_arrival_times_s'])} targets")
    return (f"{summary['scenario'] or 'scenario'}: {outcome}"
            f"{f' in {ttg:.1f} s' if ttg is not None else ''}; "
            f"planned {summary['planned_length_m']:.3f} m, travelled "
            f"{summary['travelled_length_m']:.3f} m; max cross-track "
            f"{1000 * summary['max_cross_track_error_m']:.1f} mm; hull clearance "
            f"{1000 * summary['hull_clearance_m']:.1f} mm; final error "
            f"{1000 * summary['final_position_error_m']:.1f} mm; jets saturated "
            f"{100 * summary['jet_saturation_fraction']:.0f} %; RTF "
            f"{summary['real_time_factor']:.0f} "
            f"({summary['planner']}/{summary['plant']}/{summary['sensor']}, "
            f"seed {summary['seed']})")


def summary_title(summary: dict[str, Any]) -> str:
    """A short figure title: the scenario and its outcome."""
    outcome = "reached goal" if summary["reached_goal"] else "did not reach goal"
    if summary["collided"]:
        outcome += ", collided"
    return f"{summary['scenario'] or 'scenario'}: {outcome}"


def summary_box(summary: dict[str, Any]) -> str:
    """The numbers of a summary, one per line, with units (for a figure's text box)."""
    ttg = summary["time_to_goal_s"]
    return "\n".join([
        f"time to goal   {'-' if ttg is None else f'{ttg:.1f} s'}",
        f"planned        {summary['planned_length_m']:.3f} m",
        f"travelled      {summary['travelled_length_m']:.3f} m",
        f"max cross-trk  {1000 * summary['max_cross_track_error_m']:.1f} mm",
        *([f"hull clear.    {1000 * summary['hull_clearance_m']:.1f} mm"]
          if summary.get("hull_clearance_m") is not None else []),
        f"min clearance  {1000 * summary['min_clearance_m']:.1f} mm",
        f"final error    {1000 * summary['final_position_error_m']:.1f} mm",
        f"{summary['planner']} / {summary['plant']}",
        f"{summary['sensor']} / {summary['controller']}, seed {summary['seed']}",
    ])


def write_outputs(result: SimulationResult, out: Path) -> list[Path]:
    """Write trajectory.csv, summary.json, diagram.dot, trajectory.png and timeseries.png.

    Every file is written atomically. trajectory.csv has one header row of
    :data:`CSV_COLUMNS` (names with units) and empty cells where there is no
    measurement yet.
    """
    from diagrams.plotting import save_figure, timeseries_figure, trajectory_figure
    from diagrams.scenario import planning_map
    from planning.maps import build_configuration_space

    out = Path(out)
    header = ",".join(CSV_COLUMNS)

    def write_csv(tmp: str) -> None:  # NaN (no measurement yet) is written as an empty cell
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(header + "\n")
            for row in result.trajectory:
                f.write(",".join("" if v != v else f"{v:.9g}" for v in row) + "\n")

    paths = [atomic_write(out / "trajectory.csv", write_csv),
             atomic_write_json(out / "summary.json", result.summary),
             atomic_write_text(out / "diagram.dot", result.graphviz)]
    s, summary = result.scenario, result.summary
    zones, space, hull = (), None, None
    if s is not None:
        if s.sensor.kind == "ndi":
            zones = s.sensor.ndi.occlusion_zones
        space = build_configuration_space(planning_map(result.map, s.planner.safety_margin))
        hull = s.plant.sphere.radius
    title = summary_title(summary)
    paths.append(save_figure(trajectory_figure(
        result.map, result.waypoints, result.trajectory, title, note=summary_box(summary),
        sensor=summary["sensor"], occlusion_zones=zones, planning_space=space, hull_radius=hull,
        order=summary.get("mission_order")),
        out / "trajectory.png"))
    cross_track = cross_track_distance(result.waypoints, result.trajectory[:, 1:3])
    paths.append(save_figure(timeseries_figure(result.trajectory, cross_track, title),
                             out / "timeseries.png"))
    return paths
