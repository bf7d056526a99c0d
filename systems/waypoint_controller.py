"""WaypointController: LOS guidance, state estimation, heading and speed loops, jet allocation."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import Value
from pydrake.systems.framework import EventStatus, LeafSystem

from systems.allocation import JetAllocator, JetParameters, allocation_matrix
from systems.guidance import (
    ControllerParameters,
    advance_waypoint,
    alpha_beta_step,
    corner_speed,
    desired_speed,
    heading_for_force,
    los_course,
    segment_frame,
    translation_force,
    wrap_angle,
)
from systems.hydrodynamics import SphereParameters, surge_drag

#: Estimator state: x, y, psi, x_dot, y_dot, psi_dot, initialised flag.
_ESTIMATE_SIZE = 7
_IDLE = [0.0, 0.0, 0.0, 0.0]


class WaypointController(LeafSystem):
    """A discrete controller that follows a waypoint polyline to its end and stops there.

    Every ``period`` seconds it (1) updates an alpha-beta estimate of pose and
    velocity from the measured pose, dead-reckoning when the measurement is
    invalid; (2) advances the active waypoint; (3) computes the LOS course, the
    desired speed, the world force that steers the velocity vector and the
    heading that lines the hull up with it, giving the wrench (X, Y, N)
    (:mod:`systems.guidance`); (4) allocates it to four
    jet thrusts in [0, T_max] (:mod:`systems.allocation`). Near the goal it
    points at the goal; once within ``goal_tolerance`` and slower than
    ``stop_speed`` the goal is reached (latched) and the jets stop. Before the
    first valid measurement, or with fewer than two waypoints, the jets idle.
    Once the goal is reached, every update returns ``EventStatus.ReachedTermination``,
    so a Simulator stops at that tick (no per-step monitor is needed).

    .. pydrake_system::
        name: WaypointController
        input_ports:
        - waypoints
        - measured_pose
        - measurement_valid
        output_ports:
        - jet_thrusts
        - status

    ``waypoints`` is abstract: an N x 2 array [m] from start to goal.
    ``status`` (2) is (active waypoint index, goal reached 0/1).

    Args:
        parameters: gains and limits.
        sphere: the plant model used for the drag feed-forward.
        jets: the jet geometry used for allocation.
    """

    #: Its update event stops a Simulator at the goal (diagrams.simulation.run needs no monitor).
    STOPS_AT_GOAL = True

    def __init__(self, parameters: ControllerParameters, sphere: SphereParameters,
                 jets: JetParameters):
        super().__init__()
        self._p = parameters
        self._sphere = sphere
        self._jets = jets
        self._allocator = JetAllocator(allocation_matrix(jets))
        self._drag = lambda speed: surge_drag(sphere, speed)
        self._cached_waypoints = None
        self._cached_path: list[tuple[float, float]] = []
        self._waypoints_port = self.DeclareAbstractInputPort(
            "waypoints", Value(np.zeros((0, 2))))
        self._pose_port = self.DeclareVectorInputPort("measured_pose", 3)
        self._valid_port = self.DeclareVectorInputPort("measurement_valid", 1)
        self._estimate_index = self.DeclareDiscreteState(_ESTIMATE_SIZE)
        self._status_index = self.DeclareDiscreteState(np.array([1.0, 0.0]))
        self._thrust_index = self.DeclareDiscreteState(4)
        self.DeclarePeriodicDiscreteUpdateEvent(parameters.period, 0.0, self._update)
        self._thrust_port = self.DeclareStateOutputPort("jet_thrusts", self._thrust_index)
        self._status_port = self.DeclareStateOutputPort("status", self._status_index)

    def get_waypoints_input_port(self):
        return self._waypoints_port

    def get_measured_pose_input_port(self):
        return self._pose_port

    def get_measurement_valid_input_port(self):
        return self._valid_port

    def get_jet_thrusts_output_port(self):
        return self._thrust_port

    def get_status_output_port(self):
        return self._status_port

    def _path(self, waypoints) -> list[tuple[float, float]]:
        """The waypoints as a list of float pairs, converted once per plan."""
        if waypoints is not self._cached_waypoints:
            self._cached_waypoints = waypoints
            self._cached_path = [(float(x), float(y)) for x, y in np.asarray(waypoints)]
        return self._cached_path

    def _update(self, context, discrete_state) -> None:
        p = self._p
        path = self._path(self._waypoints_port.Eval(context))
        measured = self._pose_port.Eval(context).tolist()
        valid = self._valid_port.Eval(context)[0] > 0.5
        estimate = context.get_discrete_state(self._estimate_index).get_value().tolist()
        index, reached = context.get_discrete_state(self._status_index).get_value().tolist()
        index = int(index)

        if estimate[6] < 0.5:  # not initialised
            if valid:
                estimate = [*measured, 0.0, 0.0, 0.0, 1.0]
        else:
            estimate = [*alpha_beta_step(estimate[:6], measured, valid, p.period,
                                         p.estimator_alpha, p.estimator_beta), 1.0]

        thrusts = _IDLE
        if estimate[6] > 0.5 and len(path) >= 2 and reached < 0.5:
            x, y, psi, vx, vy, r = estimate[:6]
            position = (x, y)
            radius = max(p.acceptance_radius, math.hypot(vx, vy) * p.anticipation_time)
            index = advance_waypoint(path, index, position, radius)
            goal = path[-1]
            distance = math.hypot(goal[0] - x, goal[1] - y)
            if distance <= p.goal_tolerance and math.hypot(vx, vy) <= p.stop_speed:
                reached = 1.0
            else:
                last = len(path) - 1
                if distance <= p.goal_tolerance:
                    course, u_d = 0.0, 0.0  # brake to rest
                else:
                    passed = False
                    if index == last:
                        s, _, length, _ = segment_frame(path[-2], goal, position)
                        passed = s >= length
                    if index == last and (distance <= p.lookahead or passed):
                        course = math.atan2(goal[1] - y, goal[0] - x)  # home on the goal
                    else:
                        course, _ = los_course(path, index, position, p.lookahead)
                    to_waypoint = math.hypot(path[index][0] - x, path[index][1] - y)
                    u_d = desired_speed(p, distance, to_waypoint,
                                        corner_speed(p, path, index))
                desired = (u_d * math.cos(course), u_d * math.sin(course))
                force = translation_force(self._drag, p.velocity_kp, desired, (vx, vy))
                psi_d = heading_for_force(force, psi, p.force_deadband)
                c, s_ = math.cos(psi), math.sin(psi)
                wrench = (
                    c * force[0] + s_ * force[1],
                    -s_ * force[0] + c * force[1],
                    p.heading_kp * wrap_angle(psi_d - psi) - p.heading_kd * r,
                )
                thrusts = self._allocator.allocate_list(wrench, self._jets.max_thrust)
        discrete_state.get_mutable_vector(self._estimate_index).SetFromVector(estimate)
        discrete_state.get_mutable_vector(self._status_index).SetFromVector([index, reached])
        discrete_state.get_mutable_vector(self._thrust_index).SetFromVector(thrusts)
        if reached > 0.5:
            return EventStatus.ReachedTermination(self, "goal reached")
        return None
