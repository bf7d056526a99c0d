import math

import numpy as np
import pytest

from systems.guidance import (
    ControllerParameters,
    advance_waypoint,
    alpha_beta_update,
    corner_cosines,
    corner_speed,
    cross_track_distance,
    desired_speed,
    heading_for_force,
    los_course,
    segment_frame,
    segment_geometries,
    translation_force,
)

WP = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])


def test_los_course_steers_back_to_the_segment():
    # 0.1 m left of the x axis with a 0.1 m lookahead: chi = atan2(-0.1, 0.1) = -45 deg.
    chi, e = los_course(WP, 1, np.array([0.3, 0.1]), lookahead=0.1)
    assert e == pytest.approx(0.1)
    assert chi == pytest.approx(-math.pi / 4)
    chi, _ = los_course(WP, 1, np.array([0.3, 0.0]), lookahead=0.1)
    assert chi == pytest.approx(0.0)


def test_waypoint_advances_in_the_acceptance_circle_or_when_passed():
    assert advance_waypoint(WP, 1, np.array([0.5, 0.0]), 0.05) == 1
    assert advance_waypoint(WP, 1, np.array([0.97, 0.01]), 0.05) == 2
    assert advance_waypoint(WP, 1, np.array([1.2, -0.3]), 0.05) == 2  # passed along-track
    assert advance_waypoint(WP, 2, np.array([1.0, 1.0]), 0.05) == 2  # never past the goal


def test_cross_track_distance():
    assert cross_track_distance(WP, np.array([0.5, 0.2])) == pytest.approx(0.2)
    assert cross_track_distance(WP, np.array([1.3, 0.5])) == pytest.approx(0.3)
    d = cross_track_distance(WP, np.array([[0.5, -0.1], [2.0, 2.0]]))
    assert d == pytest.approx([0.1, math.sqrt(2)])


def test_alpha_beta_filter_locks_onto_constant_velocity():
    pose, rate = np.zeros(3), np.zeros(3)
    velocity = np.array([0.1, -0.05, 0.02])
    dt = 0.02
    for k in range(1, 600):
        pose, rate = alpha_beta_update(pose, rate, velocity * k * dt, True, dt, 0.5, 0.1)
    assert rate == pytest.approx(velocity, abs=1e-6)
    # Without measurements it dead-reckons.
    p2, r2 = alpha_beta_update(pose, rate, np.zeros(3), False, dt, 0.5, 0.1)
    assert p2 == pytest.approx(pose + dt * rate) and r2 == pytest.approx(rate)


def test_speed_profile():
    p = ControllerParameters()  # cruise 0.1 m/s, a_brake 0.02 m/s^2
    assert desired_speed(p, 5.0) == pytest.approx(0.1)
    # sqrt(2 * 0.02 * 0.1) = 0.0632 m/s at 0.1 m from the goal.
    assert desired_speed(p, 0.1) == pytest.approx(math.sqrt(0.004))
    assert desired_speed(p, 0.0) == 0.0
    # A 90 deg corner: pass it at the floor, 25 % of cruise.
    assert corner_speed(p, WP, 1) == pytest.approx(0.025)
    assert desired_speed(p, 5.0, 0.0, 0.025) == pytest.approx(0.025)


def test_force_and_heading():
    drag = lambda speed: 2.0 * speed  # noqa: E731
    f = translation_force(drag, 10.0, np.array([0.1, 0.0]), np.array([0.0, 0.05]))
    assert f == pytest.approx([0.2 + 1.0, -0.5])
    assert heading_for_force(np.array([1.0, 1.0]), 0.0, 0.02) == pytest.approx(math.pi / 4)
    # A force behind the hull: push backwards instead of turning around.
    assert heading_for_force(np.array([-1.0, 0.0]), 0.1, 0.02) == pytest.approx(0.0)
    assert heading_for_force(np.array([0.001, 0.0]), 0.7, 0.02) == 0.7  # deadband


def test_bad_controller_parameters():
    with pytest.raises(ValueError, match="controller.period"):
        ControllerParameters(period=0.0)
    with pytest.raises(ValueError, match="controller.estimator_alpha"):
        ControllerParameters(estimator_alpha=1.5)


def test_precomputed_geometry_gives_the_same_values_to_the_last_bit():
    # The controller computes each segment's geometry and each corner's cosine once per
    # plan; with them the per-tick functions must return exactly what they compute alone.
    rng = np.random.default_rng(5)
    p = ControllerParameters()
    for _ in range(200):
        path = [tuple(map(float, v)) for v in rng.uniform(-3, 3, size=(rng.integers(2, 7), 2))]
        if rng.random() < 0.2:  # a repeated waypoint: a zero-length segment
            path.insert(1, path[0])
        geometries, cosines = segment_geometries(path), corner_cosines(path)
        for _ in range(5):
            position = tuple(map(float, rng.uniform(-3, 3, size=2)))
            index = int(rng.integers(1, len(path)))
            radius = float(rng.uniform(0, 2))
            assert (advance_waypoint(path, index, position, radius, None, geometries)
                    == advance_waypoint(path, index, position, radius))
            assert (los_course(path, index, position, 0.1, geometries)
                    == los_course(path, index, position, 0.1))
            assert (segment_frame(path[index - 1], path[index], position, geometries[index])
                    == segment_frame(path[index - 1], path[index], position))
            assert corner_speed(p, path, index, cosines) == corner_speed(p, path, index)


def test_desired_speed_is_the_min_of_its_three_limits_for_any_input():
    # desired_speed writes min and max as conditional expressions (no builtin calls per
    # tick); they must keep the builtins' values, zeros' signs and infinities included.
    rng = np.random.default_rng(8)
    p = ControllerParameters()
    values = [0.0, -0.0, math.inf, 1e-300, -1e-300, 0.05, 3.0]
    cases = [(float(a), float(b), float(c)) for a in values for b in values for c in values]
    cases += [tuple(map(float, rng.normal(size=3))) for _ in range(300)]
    for goal, waypoint, speed in cases:
        speed = abs(speed)
        braking = math.sqrt(2.0 * p.braking_deceleration * max(goal, 0.0))
        corner = math.sqrt(min(speed, p.cruise_speed) ** 2
                           + 2.0 * p.braking_deceleration * max(waypoint, 0.0))
        expected = min(p.cruise_speed, braking, corner)
        got = desired_speed(p, goal, waypoint, speed)
        assert got == expected and math.copysign(1, got) == math.copysign(1, expected)


def _cross_track_broadcast(waypoints, position):
    """The K x S x 2 broadcast cross_track_distance used before issue 13 (the reference)."""
    points = np.atleast_2d(np.asarray(position, dtype=float))
    a, b = np.asarray(waypoints[:-1], dtype=float), np.asarray(waypoints[1:], dtype=float)
    d = b - a
    length2 = np.maximum(np.sum(d * d, axis=1), 1e-300)
    rel = points[:, None, :] - a[None, :, :]
    t = np.clip(np.sum(rel * d[None], axis=2) / length2[None], 0.0, 1.0)
    nearest = a[None] + t[..., None] * d[None]
    return np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")  # the inf point
@pytest.mark.parametrize("scale", [1e-9, 1.0, 1e9])
def test_cross_track_distance_is_the_broadcasts_to_the_bit(scale):
    rng = np.random.default_rng(5)
    waypoints = np.vstack([rng.uniform(-1, 1, size=(12, 2)), [[0.3, 0.3], [0.3, 0.3]]]) * scale
    points = np.vstack([rng.uniform(-2, 2, size=(400, 2)) * scale, waypoints,
                        [[np.nan, 0.0], [np.inf, 1.0]]])
    ours, reference = cross_track_distance(waypoints, points), _cross_track_broadcast(
        waypoints, points)
    assert np.array_equal(ours, reference, equal_nan=True)
    assert np.array_equal(ours[:-2].view(np.uint64), reference[:-2].view(np.uint64))
    assert cross_track_distance(waypoints, points[3]) == reference[3]


def test_cross_track_distance_needs_a_segment():
    with pytest.raises(ValueError, match="at least 2 points"):
        cross_track_distance(np.array([[0.0, 0.0]]), np.array([[1.0, 1.0]]))
