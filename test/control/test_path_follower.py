"""Pure pursuit: the law against its geometry, and closed loops on a line and a circle."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from vehicle_sim.control.interface import Observation
from vehicle_sim.control.loop import tick_answer
from vehicle_sim.control.path_follower import (
    PurePursuit,
    PurePursuitParams,
    predicted_pose,
    pursuit_curvature,
)
from vehicle_sim.errors import SimulationError
from vehicle_sim.runner import run
from vehicle_sim.tracks.path import Path, circle, straight

from .conftest import scenario

WHEELBASE, REAR = 3.0, 1.5  # the exercise car


def follower(
    path: Path, preview: float = 0.0, lookahead: float = 5.0, prediction: float = 0.0
) -> PurePursuit:
    params = PurePursuitParams(preview, lookahead, prediction)
    return PurePursuit(path, params, wheelbase=WHEELBASE, rear=REAR, max_steering_angle=0.6)


@pytest.mark.parametrize('lookahead', [4.0, 8.0, 12.0])
@pytest.mark.parametrize('offset', [-1.0, 0.2, 1.5])
def test_curvature_is_two_sin_alpha_over_the_distance(lookahead: float, offset: float) -> None:
    """Rear axle ``offset`` left of a straight path, heading along it: the goal point lies
    ``lookahead`` ahead on the path, at bearing alpha = atan2(-offset, lookahead)."""
    law = follower(straight(), lookahead=lookahead)
    obs = Observation(0.0, 10.0 + REAR, offset, 0.0, 1.0, 0.0, 0.0)
    alpha = math.atan2(-offset, lookahead)
    kappa = 2.0 * math.sin(alpha) / math.hypot(lookahead, offset)
    assert law.update(obs).steering_angle == pytest.approx(math.atan(WHEELBASE * kappa), 1e-12)
    assert pursuit_curvature(alpha, math.hypot(lookahead, offset)) == kappa


@pytest.mark.parametrize('lookahead', [3.0, 8.0, 20.0])
def test_on_a_circle_the_steer_is_the_kinematic_one(lookahead: float) -> None:
    radius = 40.0
    law = follower(circle(radius, spacing=0.05), lookahead=lookahead)
    phi = 0.3  # rear axle on the circle, heading along its tangent
    rx, ry = radius * math.sin(phi), radius * (1.0 - math.cos(phi))
    obs = Observation(0.0, rx + REAR * math.cos(phi), ry + REAR * math.sin(phi), phi, 5, 0, 0)
    assert law.update(obs).steering_angle == pytest.approx(math.atan(WHEELBASE / radius), 1e-5)


@pytest.mark.parametrize('prediction', [0.1, 0.5])
def test_predicted_on_a_circle_the_steer_is_still_the_kinematic_one(prediction: float) -> None:
    """The kinematic car (rear axle without side slip: v = r b) on the circle stays on it, so
    the prediction moves the pose along the circle and leaves the steer exact."""
    radius, u = 40.0, 15.0
    law = follower(circle(radius, spacing=0.05), lookahead=6.0, prediction=prediction)
    phi = 0.3
    rx, ry = radius * math.sin(phi), radius * (1.0 - math.cos(phi))
    r = u / radius
    obs = Observation(
        0.0, rx + REAR * math.cos(phi), ry + REAR * math.sin(phi), phi, u, r * REAR, r
    )
    assert law.update(obs).steering_angle == pytest.approx(math.atan(WHEELBASE / radius), 1e-5)


@pytest.mark.parametrize(('u', 'v', 'r'), [(20.0, 0.0, 0.5), (15.0, -1.2, -0.3), (5.0, 2.0, 2.0)])
@pytest.mark.parametrize('horizon', [0.05, 0.3, 2.0])
def test_the_predicted_pose_is_on_the_arc_of_the_held_twist(
    u: float, v: float, r: float, horizon: float
) -> None:
    """Held (u, v, r), the CG circles the centre p + R(yaw) (-v, u) / r: the pose after T is
    the observed one turned by r T about that centre."""
    x, y, yaw = 3.0, -2.0, 0.7
    c, s = math.cos(yaw), math.sin(yaw)
    cx, cy = x + (c * -v - s * u) / r, y + (s * -v + c * u) / r
    turn = r * horizon
    ex = cx + math.cos(turn) * (x - cx) - math.sin(turn) * (y - cy)
    ey = cy + math.sin(turn) * (x - cx) + math.cos(turn) * (y - cy)
    got = predicted_pose(Observation(0.0, x, y, yaw, u, v, r), horizon)
    assert got == pytest.approx((ex, ey, yaw + turn), rel=1e-12, abs=1e-12)


def test_without_yaw_rate_the_prediction_is_a_straight_line() -> None:
    yaw = -0.4
    got = predicted_pose(Observation(0.0, 1.0, 2.0, yaw, 10.0, 1.0, 0.0), 0.2)
    c, s = math.cos(yaw), math.sin(yaw)
    assert got == pytest.approx((1.0 + 0.2 * (10 * c - s), 2.0 + 0.2 * (10 * s + c), yaw), 1e-14)


def test_the_prediction_steers_for_where_the_car_will_be() -> None:
    """On a straight path, heading along it but yawing left: plain pursuit sees no error, the
    predicted pose has turned left, so the law steers right (back to the path) already."""
    obs = Observation(0.0, 10.0 + REAR, 0.0, 0.0, 15.0, 0.0, 0.3)
    assert follower(straight(), prediction=0.0).update(obs).steering_angle == 0.0
    assert follower(straight(), prediction=0.1).update(obs).steering_angle < -0.01


def test_the_steer_is_clamped_to_the_vehicles_limit() -> None:
    law = follower(straight(), lookahead=1.0)
    obs = Observation(0.0, REAR, -5.0, 0.0, 1.0, 0.0, 0.0)  # far right of the path
    assert law.update(obs).steering_angle == 0.6


def test_only_the_steering_channel_is_commanded() -> None:
    answer = follower(straight()).update(Observation(0.0, 0.0, 0.0, 0.0, 10.0, 0.0, 0.0))
    assert math.isnan(answer.drive_torque) and math.isnan(answer.brake_torque)


def _follow(
    path: dict[str, Any], u: float, duration: float, **initial: float
) -> dict[str, np.ndarray]:
    s = scenario(
        duration=duration,
        initial={'u': u, **initial},
        controllers=[
            {'type': 'path_follower', 'path': path, 'preview_time': 0.45},
            {'type': 'speed', 'target_speed': u},
        ],
    )
    return run(s).columns


def test_a_lateral_offset_on_a_straight_line_dies_out() -> None:
    c = _follow({'type': 'straight', 'y0': 1.0}, 20.0, 6.0)  # starts 1 m right of the line
    offset = c['y'] - 1.0
    assert offset[0] == -1.0
    assert np.max(np.abs(offset[3000:])) < 0.02  # after 3 s (preview 9 m at 20 m/s)
    assert np.max(np.abs(offset[5000:])) < 1e-3
    assert np.max(offset) < 0.15  # overshoot below 15 %


def test_at_low_speed_on_a_circle_the_steady_steer_tends_to_l_over_r() -> None:
    radius, u = 30.0, 3.0
    c = _follow({'type': 'circle', 'radius': radius}, u, 20.0, r=u / radius)
    last = slice(15000, None)
    steer = c['steering_angle'][last]
    assert np.ptp(steer) < 1e-3  # steady up to the polyline's chords (0.5 m)
    assert np.mean(steer) == pytest.approx(math.atan(WHEELBASE / radius), rel=5e-3)
    rx = c['x'][last] - REAR * np.cos(c['yaw'][last])  # the rear axle follows the path
    ry = c['y'][last] - REAR * np.sin(c['yaw'][last])
    assert np.max(np.abs(np.hypot(rx, ry - radius) - radius)) < 0.01


OVERFLOWS = (
    r'no finite steer toward the goal point \(inf, nan\) 5 m ahead on the path from the rear '
    r'axle at \(1e\+308, 1\.0\)'
)


@pytest.mark.parametrize(  # finite poses where the geometry overflows
    ('x', 'why'), [(1e308, OVERFLOWS), (-1e308, r'no finite steer toward .* \(-inf, nan\)')]
)
def test_a_steer_that_cannot_be_computed_is_an_error_naming_controller_and_tick(
    x: float, why: str
) -> None:
    """Not NaN: that reads as "not commanding", and the events' steer would stay on."""
    law = follower(straight())
    obs = Observation(0.02, x, 1.0, 0.0, 10.0, 0.0, 0.0)
    with pytest.raises(SimulationError, match=why):
        law.update(obs)
    pattern = rf"controller 'path_follower' could not answer tick 20 \(t = 0\.02 s\): {why}"
    with pytest.raises(SimulationError, match=pattern):
        tick_answer(law, 20, 1_000_000, obs)
