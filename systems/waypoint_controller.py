"""WaypointController: LOS guidance, state estimation, heading and speed loops, jet allocation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.common.value import AbstractValue, Value
from pydrake.systems.framework import EventStatus, LeafSystem, ValueProducer

from systems.allocation import JetAllocator, JetParameters, allocation_matrix
from systems.guidance import (
    ControllerParameters,
    advance_waypoint,
    alpha_beta_step,
    corner_cosines,
    corner_speed,
    desired_speed,
    heading_for_force,
    los_course,
    segment_frame,
    segment_geometries,
    translation_force,
    wrap_angle,
)
from systems.hydrodynamics import SphereParameters, surge_drag_function

try:  # the common tick in C (built by pip install; see systems/_controller_core.c)
    from systems import _controller_core
except ImportError:  # built without a C compiler: the Python code alone, the same floats
    _controller_core = None

#: Estimator state: x, y, psi, x_dot, y_dot, psi_dot, initialised flag, time since the
#: last valid sample [s].
_ESTIMATE_SIZE = 8
_IDLE = (0.0, 0.0, 0.0, 0.0)


class WaypointController(LeafSystem):
    """A discrete controller that follows a waypoint polyline to its end and stops there.

    Every ``period`` seconds it (1) updates an alpha-beta estimate of pose and
    velocity from the measured pose, dead-reckoning when the measurement is
    invalid; (2) advances the active waypoint; (3) computes the LOS course, the
    desired speed, the world force that steers the velocity vector and the
    heading that lines the hull up with it, giving the wrench (X, Y, N)
    (:mod:`systems.guidance`); (4) allocates it optimally to four
    jet thrusts in [0, T_max] (:mod:`systems.allocation`). Near the goal it
    points at the goal; once within ``goal_tolerance`` and slower than
    ``stop_speed`` the goal is reached (latched) and the jets stop. Before the
    first valid measurement, or with fewer than two waypoints, the jets idle.
    After ``max_dead_reckoning`` seconds without a valid sample it holds: it
    brakes to rest (in water against the velocity its model predicts, on land by
    stopping the gait) and then commands zero thrust; the first valid sample
    restarts the estimate from the measurement and the run resumes. Once the goal
    is reached, every update returns ``EventStatus.ReachedTermination``, so a
    Simulator stops at that tick (``diagrams.simulation.run`` needs no per-step
    monitor).

    Multi-target missions: the optional ``target_flags`` input marks the waypoints
    that are targets. The active waypoint never moves past the next unreached
    target. With ``dwell_time`` 0 the robot passes it at its corner speed and it
    counts as reached within ``target_tolerance``; with ``dwell_time`` > 0 the
    speed profile brakes to rest at it, it counts as reached once within the
    tolerance and slower than ``stop_speed``, and the robot holds there (homing
    back when pushed out of the tolerance) for ``dwell_time`` seconds before it
    leaves. Near a target it homes on it, as on the goal. The goal counts as
    reached only after every target.

    The waypoints, converted once per plan to float pairs, the target indices and
    the segments' geometry live in a cache entry of the Context (invalidated when
    the waypoints or target flags change).

    Speed (issue 13): the common tick (a started estimate, tracking not lost for long,
    no targets, not dwelling) runs in C, ``systems/_controller_core.c``, which repeats
    the arithmetic of this class's Python code operation for operation and gives the
    same floats (``tests/systems/test_controller_core.py`` compares both, bit for bit,
    on hostile states and in closed loop). Every other tick, every input that is not
    finite, every floating-point exception, an int parameter beyond 2**26 (which a
    double does not hold as Python compares it) and a ``jets.max_thrust`` changed since
    construction run the Python code, which stays the reference. Where the extension
    was not built (no C compiler at install) all ticks run in Python: the same results,
    a paper run about 17 % slower (0.21 s against 0.18 s). ``compiled=False`` forces the
    Python code.

    .. pydrake_system::
        name: WaypointController
        input_ports:
        - waypoints
        - measured_pose
        - measurement_valid
        - target_flags (optional)
        - mode (optional)
        output_ports:
        - jet_thrusts
        - status
        - mission_status

    ``waypoints`` is abstract: an N x 2 array [m] from start to goal.
    ``target_flags`` is abstract: N bools, True at the target waypoints (unconnected:
    no targets). ``status`` (2) is (active waypoint index, goal reached 0/1).
    ``mission_status`` (2) is (targets reached so far, seconds dwelt at the current
    target, -1 when not dwelling).

    Args:
        parameters: gains and limits.
        sphere: the plant model used for the drag feed-forward.
        jets: the jet geometry used for allocation.
        speed_limit: the plant mode's speed limit [m/s] (the gait limit on land); the
            cruise speed of the speed profile is capped by it.
        coasting_plant: True when the robot coasts on at zero thrust (water): a hold then
            brakes along the model's predicted velocity (:meth:`_brake`). False (land):
            zero thrust stops the gait, so a hold just stops the jets.
        land_speed_limit: for a hybrid (amphibious) plant, the gait's speed limit [m/s].
            Then the ``mode`` input (0 land, 1 water, from the plant) chooses each tick
            the mode's speed (cruise capped by this limit on land, by ``speed_limit``
            in water) and whether the robot coasts (in water) or stops (on land).
            None: the ``mode`` input is ignored.
        compiled: run the common tick in C when the extension is built (the same
            floats); False: every tick in Python.
    """

    #: Its update event stops a Simulator at the goal (diagrams.simulation.run needs no monitor).
    STOPS_AT_GOAL = True

    def __init__(self, parameters: ControllerParameters, sphere: SphereParameters,
                 jets: JetParameters, speed_limit: float = math.inf,
                 coasting_plant: bool = True, land_speed_limit: float | None = None,
                 compiled: bool = True):
        super().__init__()
        self._coasting_plant = bool(coasting_plant)
        if not speed_limit > 0:
            raise ValueError(f"speed_limit: must be > 0, got {speed_limit}")
        if land_speed_limit is not None and not land_speed_limit > 0:
            raise ValueError(f"land_speed_limit: must be > 0, got {land_speed_limit}")
        self._p = dataclasses.replace(
            parameters, cruise_speed=min(parameters.cruise_speed, speed_limit))
        self._p_land = None if land_speed_limit is None else dataclasses.replace(
            parameters, cruise_speed=min(parameters.cruise_speed, land_speed_limit))
        self._sphere = sphere
        self._jets = jets
        self._allocator = JetAllocator(allocation_matrix(jets))
        self._drag = surge_drag_function(sphere)  # drag [N] at a speed [m/s]
        # The C tick's parameters (water, land), or None: every tick in Python.
        self._core = self._core_land = None
        # The jets' T_max the C tick holds (the Python code and the plants read
        # jets.max_thrust each tick: where it has changed since, the Python code runs).
        self._core_max_thrust = jets.max_thrust
        allocation = self._allocator.straight_line_constants()
        if compiled and _controller_core is not None and allocation is not None \
                and _doubles_suffice(self._p) and (self._p_land is None
                                                   or _doubles_suffice(self._p_land)):
            self._core = self._core_parameters(self._p, allocation)
            if self._p_land is not None:
                self._core_land = self._core_parameters(self._p_land, allocation)
        self._waypoints_port = self.DeclareAbstractInputPort(
            "waypoints", Value(np.zeros((0, 2))))
        self._flags_port = self.DeclareAbstractInputPort(
            "target_flags", Value(np.zeros(0, dtype=bool)))
        self._route_cache = self.DeclareCacheEntry(
            "(waypoints as (x, y) float pairs, indices of the target waypoints)",
            ValueProducer(allocate=lambda: AbstractValue.Make(([], [], [], [], None)),
                          calc=self._calc_route),
            {self._flags_port.ticket(), self._waypoints_port.ticket()})
        self._pose_port = self.DeclareVectorInputPort("measured_pose", 3)
        self._valid_port = self.DeclareVectorInputPort("measurement_valid", 1)
        self._mode_port = self.DeclareVectorInputPort("mode", 1)
        # One group read and written every tick: the estimate, then the status and the
        # mission status (index, reached, count, dwell); the output groups below hold
        # copies of the last two pairs, rewritten only when they change.
        self._memory_index = self.DeclareDiscreteState(
            np.array([0.0] * _ESTIMATE_SIZE + [1.0, 0.0, 0.0, -1.0]))
        self._status_index = self.DeclareDiscreteState(np.array([1.0, 0.0]))
        self._thrust_index = self.DeclareDiscreteState(4)
        self._mission_index = self.DeclareDiscreteState(np.array([0.0, -1.0]))
        self.DeclarePeriodicDiscreteUpdateEvent(parameters.period, 0.0, self._update)
        self._thrust_port = self.DeclareStateOutputPort("jet_thrusts", self._thrust_index)
        self._status_port = self.DeclareStateOutputPort("status", self._status_index)
        self._mission_port = self.DeclareStateOutputPort("mission_status", self._mission_index)

    def get_waypoints_input_port(self):
        return self._waypoints_port

    def get_measured_pose_input_port(self):
        return self._pose_port

    def get_measurement_valid_input_port(self):
        return self._valid_port

    def get_mode_input_port(self):
        return self._mode_port

    def get_jet_thrusts_output_port(self):
        return self._thrust_port

    def get_status_output_port(self):
        return self._status_port

    def get_target_flags_input_port(self):
        return self._flags_port

    def get_mission_status_output_port(self):
        return self._mission_port

    def _core_parameters(self, p: ControllerParameters, allocation):
        """The C tick's parameters: the gains of ``p``, the drag, the allocation's constants."""
        pinv, null, force_cap, moment_cap, yaw_up, yaw_down = allocation
        return _controller_core.make_params([
            p.period, p.lookahead, p.acceptance_radius, p.anticipation_time, p.cruise_speed,
            p.braking_deceleration, p.min_corner_fraction, p.heading_kp, p.heading_kd,
            p.velocity_kp, p.force_deadband, p.goal_tolerance, p.stop_speed,
            p.estimator_alpha, p.estimator_beta, p.max_dead_reckoning,
            self._sphere.linear_damping, self._sphere.quadratic_damping,
            float(self._jets.max_thrust), force_cap, moment_cap, yaw_up, yaw_down,
            *(float(v) for row in pinv for v in row), *(float(v) for v in null)])

    def _calc_route(self, context, value) -> None:
        """(The waypoints as a list of float pairs, the indices of the flagged waypoints in
        order, the segments' geometry, the corners' cosines, the same for the C tick or
        None): the cache entry's calc, one Eval a tick for all (computed once per plan, not
        each tick)."""
        waypoints = np.asarray(self._waypoints_port.Eval(context), dtype=float).reshape(-1, 2)
        flags = np.asarray(self._flags_port.Eval(context) if self._flags_port.HasValue(context)
                           else np.zeros(0, dtype=bool), dtype=bool).reshape(-1)
        if flags.size and flags.size != len(waypoints):
            raise ValueError(f"target_flags: {flags.size} flags for {len(waypoints)} waypoints")
        path = [(float(x), float(y)) for x, y in waypoints]
        targets = [int(k) for k in np.flatnonzero(flags)]
        geometries, cosines = segment_geometries(path), corner_cosines(path)
        compiled = None
        if self._core is not None and not targets and len(path) >= 2:
            compiled = _CompiledRoute(_controller_core.make_route(path, geometries, cosines))
        value.set_value((path, targets, geometries, cosines, compiled))

    def _brake(self, estimate: list[float]) -> list[float] | tuple[float, ...]:
        """Jet thrusts that brake a coasting robot without measurements; updates the estimate.

        The force opposes the predicted world velocity (the velocity loop with a zero
        set point, no yaw moment: the hull already lines up with its track), and the
        prediction follows the sphere's world-frame translational model
        (m + a) v_dot = F - drag(|v|) v / |v| (an isotropic sphere has no Coriolis term
        there). Below ``stop_speed`` the prediction is rest and the jets stop.
        """
        p = self._p
        psi, vx, vy = estimate[2], estimate[3], estimate[4]
        estimate[5] = 0.0
        speed = math.hypot(vx, vy)
        if speed <= p.stop_speed:
            estimate[3:5] = [0.0, 0.0]
            return _IDLE
        fx, fy = -p.velocity_kp * vx, -p.velocity_kp * vy
        c, s_ = math.cos(psi), math.sin(psi)
        thrusts = self._allocator.allocate_floats((c * fx + s_ * fy, -s_ * fx + c * fy, 0.0),
                                                  self._jets.max_thrust)
        bx, by, _ = (self._allocator.B @ thrusts).tolist()
        drag = self._drag(speed) / speed
        inertia = self._sphere.mass + self._sphere.added_mass
        estimate[3] = vx + p.period * (c * bx - s_ * by - drag * vx) / inertia
        estimate[4] = vy + p.period * (s_ * bx + c * by - drag * vy) / inertia
        return thrusts

    def _update(self, context, discrete_state):
        # Plain Python floats in locals throughout (the inputs and the state as lists, then
        # unpacked): the simulator calls this 50 times a simulated second, and numpy's
        # per-call overhead on 3-vectors, or building lists and slicing them, would
        # dominate. The arithmetic is that of the pure functions of systems.guidance, in
        # the same order (so the same IEEE results).
        p = self._p
        coasting = self._coasting_plant
        core = self._core
        if self._p_land is not None and self._mode_port.HasValue(context):
            on_land = self._mode_port.Eval(context)[0] < 0.5
            p = self._p_land if on_land else self._p
            core = self._core_land if on_land else self._core
            coasting = not on_land
        path, targets, geometries, cosines, compiled = self._route_cache.Eval(context)
        if compiled is not None and self._jets.max_thrust == self._core_max_thrust:
            # the common tick in C (None: not handled, memory untouched)
            memory_view = discrete_state.get_mutable_value(self._memory_index)
            flags = _controller_core.step(core, compiled.route, memory_view,
                                          self._pose_port.Eval(context),
                                          self._valid_port.Eval(context),
                                          discrete_state.get_mutable_value(self._thrust_index))
            if flags is not None:  # 1: the status changed; 2: the goal is reached
                if flags & 1:
                    discrete_state.get_mutable_value(self._status_index)[:] = memory_view[8:10]
                if flags & 2:
                    return EventStatus.ReachedTermination(self, "goal reached")
                return None
        measured = self._pose_port.Eval(context).tolist()
        valid = self._valid_port.Eval(context).tolist()[0] > 0.5  # (a Python bool)
        # discrete_state starts as a copy of the context's discrete state (Drake fills it
        # before calling the handler): the memory group is read from it and written back
        # through the same view, one pydrake call for both.
        memory_view = discrete_state.get_mutable_value(self._memory_index)
        memory = memory_view.tolist()
        # The estimate (pose, world velocity, started flag, time since the last valid
        # sample [s]), then the status (active waypoint, reached) and the mission status.
        x, y, psi, vx, vy, r, started, lost, index0, reached0, count0, dwell0 = memory
        index, reached = int(index0), reached0
        period = p.period

        holding = lost > p.max_dead_reckoning  # before this sample
        since = lost + period  # time since the last valid sample [s]
        lost = 0.0 if valid else lost + period
        if started < 0.5 or (holding and valid):  # (re)start from the measurement
            if valid:
                x, y, psi = measured
                vx = vy = r = 0.0
                started = 1.0
        else:
            x, y, psi, vx, vy, r = alpha_beta_step((x, y, psi, vx, vy, r), measured, valid,
                                                   period, p.estimator_alpha,
                                                   p.estimator_beta, since)

        thrusts = _IDLE
        count, dwell = count0, dwell0
        if lost > p.max_dead_reckoning:  # tracking lost too long: hold
            if coasting and started > 0.5:
                estimate = [x, y, psi, vx, vy, r, started, lost]
                thrusts = self._brake(estimate)
                vx, vy, r = estimate[3], estimate[4], estimate[5]
            else:
                vx = vy = r = 0.0
        elif started > 0.5 and len(path) >= 2 and reached < 0.5:
            position = (x, y)
            speed = math.hypot(vx, vy)
            count = int(count)
            radius = speed * p.anticipation_time
            radius = radius if radius > p.acceptance_radius else p.acceptance_radius
            course = u_d = None
            if dwell >= 0:  # dwelling at the target just reached (the active waypoint)
                dwell += period
                if dwell >= p.dwell_time - 1e-9:
                    dwell = -1.0  # leave on this tick
                else:
                    tx, ty = path[index]
                    gap = math.hypot(tx - x, ty - y)
                    if gap <= p.target_tolerance:
                        course, u_d = 0.0, 0.0  # hold at rest
                    else:  # pushed off: home back slowly
                        course = math.atan2(ty - y, tx - x)
                        u_d = desired_speed(p, gap)
            if course is None:
                upcoming = targets[count] if count < len(targets) else None
                index = advance_waypoint(path, index, position, radius, upcoming,
                                         geometries)
                if upcoming is not None and index == upcoming:
                    tx, ty = path[index]
                    gap = math.hypot(tx - x, ty - y)
                    stops = p.dwell_time > 0
                    # Reached only on a fresh sample, as the goal, not on dead reckoning.
                    if valid and gap <= p.target_tolerance and (not stops
                                                                or speed <= p.stop_speed):
                        count += 1  # target reached
                        if stops:
                            dwell, course, u_d = 0.0, 0.0, 0.0
                        else:
                            upcoming = targets[count] if count < len(targets) else None
                            index = advance_waypoint(path, index, position, radius,
                                                     upcoming, geometries)
            if course is None:
                goal = path[-1]
                distance = math.hypot(goal[0] - x, goal[1] - y)
                last = len(path) - 1
                done = count >= len(targets)  # every target reached: the goal is next
                upcoming = None if done else targets[count]
                # Reached only on a fresh sample, not on a dead-reckoned estimate.
                if done and valid and distance <= p.goal_tolerance and speed <= p.stop_speed:
                    reached = 1.0
                elif done and distance <= p.goal_tolerance:
                    course, u_d = 0.0, 0.0  # brake to rest
                else:
                    # The active waypoint is the next stop when it is the goal, or a
                    # target the robot stops at; a pass-through target is homed on too.
                    at_target = upcoming is not None and index == upcoming
                    # Brake for the next stop: the goal once every target is reached, a
                    # target the robot dwells at, none before a pass-through target (the
                    # corner speeds slow it there; a round trip's goal is its start).
                    stop_distance = distance
                    if upcoming is not None:
                        stop_distance = math.inf if p.dwell_time <= 0 else math.hypot(
                            path[upcoming][0] - x, path[upcoming][1] - y)
                    aim = path[index]
                    aim_distance = math.hypot(aim[0] - x, aim[1] - y)
                    if at_target and p.dwell_time > 0 and aim_distance <= p.target_tolerance:
                        course, u_d = 0.0, 0.0  # at the stop, still too fast to count: brake
                    else:
                        passed = False
                        if index == last or at_target:
                            s, _, length, _ = segment_frame(path[index - 1], aim, position,
                                                            geometries[index])
                            passed = s >= length
                        if (index == last or at_target) and (aim_distance <= p.lookahead
                                                             or passed):
                            course = math.atan2(aim[1] - y, aim[0] - x)  # home on it
                        else:
                            course, _ = los_course(path, index, position, p.lookahead,
                                                   geometries)
                        u_d = desired_speed(p, stop_distance, aim_distance,
                                            corner_speed(p, path, index, cosines))
            if course is not None:
                desired = (u_d * math.cos(course), u_d * math.sin(course))
                force = translation_force(self._drag, p.velocity_kp, desired, (vx, vy))
                psi_d = heading_for_force(force, psi, p.force_deadband)
                c, s_ = math.cos(psi), math.sin(psi)
                wrench = (
                    c * force[0] + s_ * force[1],
                    -s_ * force[0] + c * force[1],
                    p.heading_kp * wrap_angle(psi_d - psi) - p.heading_kd * r,
                )
                thrusts = self._allocator.allocate_floats(wrench, self._jets.max_thrust)
            count = float(count)
        # (discrete_state starts as a copy of the state: unchanged groups need no write)
        memory_view[:] = (
            x, y, psi, vx, vy, r, started, lost, index, reached, count, dwell)
        if index != index0 or reached != reached0:
            discrete_state.get_mutable_value(self._status_index)[:] = (index, reached)
        discrete_state.get_mutable_value(self._thrust_index)[:] = thrusts
        if count != count0 or dwell != dwell0:
            discrete_state.get_mutable_value(self._mission_index)[:] = (count, dwell)
        if reached > 0.5:
            return EventStatus.ReachedTermination(self, "goal reached")
        return None


def _doubles_suffice(p: ControllerParameters) -> bool:
    """True when the C tick, which holds every parameter as a double, gives the Python
    code's results: each one a float, or an int of at most 2**26 (exact as a double, and
    so is its square). Python compares a larger int with a float exactly (2.0**60 <
    2**60 + 1) and squares an int exactly, the C tick would use its rounded double."""
    return all(isinstance(v, float) or abs(v) <= 2**26
               for v in (getattr(p, f.name) for f in dataclasses.fields(p)))


class _CompiledRoute:
    """The route for the C tick (a capsule of C arrays), kept as is when Drake copies the
    cache value that holds it (it never changes; a capsule cannot be copied)."""

    __slots__ = ("route",)

    def __init__(self, route):
        self.route = route

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self
