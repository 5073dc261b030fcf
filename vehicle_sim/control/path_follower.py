"""Lateral control along a reference path: pure pursuit with a speed-proportional lookahead.

Law (Coulter 1992): the rear axle centre R (b behind the CG) and a goal point G on the path,
the lookahead L_d = max(``min_lookahead``, ``preview_time`` |u|) of arc length past R's nearest
path point; alpha = direction of RG relative to the heading. The circle through R, tangent to
the heading, through G has curvature kappa = 2 sin(alpha) / |RG|, and the kinematic single
track drives it with the front steer delta = atan(l kappa) (l the wheelbase), clamped to the
vehicle's steer limit. With ``prediction_time`` T > 0, R and the heading are those of the pose
predicted T ahead (:func:`predicted_pose`: the observed u, v and r held), so the steer is the
one the car will need when its response has caught up: it compensates the lag from steer to
heading (tyre slip build-up, yaw inertia) and the control delay, which plain pure pursuit
answers late.

Why pure pursuit: it needs nothing of the vehicle but l and b, has no state to wind up, and is
exact for the kinematic car (on a circle of radius R its steer is atan(l / R), a curvature
2 sin(alpha) / L_d at any lookahead, with or without prediction), which the tests check;
Stanley steers on the front axle's heading error and jumps at every kink of a polyline, a
preview driver model needs the vehicle's handling parameters. The lookahead is a preview time.
The default, 0.45 s (near a driver's 0.5 to 1 s; the ISO 4138 circle scenarios use it), rounds
a path's sharp corners as a driver cuts them. A path that already runs a margin inside the
cones leaves nothing to cut: the shipped double lane change (``iso3888_double_lane_change``)
follows the track's optimal line (:mod:`.corridor`) with a fixed 3 m lookahead and a 0.1 s
prediction (docs/guide/controllers.md gives the measured choice). The price is a lateral
offset on a curve growing with the lateral acceleration (the rear axle slips sideways, which
the kinematic law ignores): handling vehicle 1 on the 100 m circle (``iso4138_constant_radius``)
has its rear axle 0.86 m outside it at 0.53 g, 2.1 m at 0.84 g.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import SimulationError
from ..tracks.path import Path
from .interface import ControlOutput, Observation


@dataclass(frozen=True)
class PurePursuitParams:
    """Lookahead L_d = max(min_lookahead [m], preview_time [s] |u|), from the rear axle of the
    pose predicted prediction_time [s] ahead (0: the observed pose)."""

    preview_time: float = 0.45
    min_lookahead: float = 3.0
    prediction_time: float = 0.0


def pursuit_curvature(alpha: float, distance: float) -> float:
    """Curvature [1/m] of the arc tangent to the heading through a point at ``distance`` [m]
    and bearing ``alpha`` [rad] from the heading."""
    return 2.0 * math.sin(alpha) / distance


def predicted_pose(obs: Observation, horizon: float) -> tuple[float, float, float]:
    """(x, y [m], yaw [rad]) in ``odom`` after ``horizon`` [s] at the observed body velocities
    u, v [m/s] and yaw rate r [rad/s] held: the constant-twist arc (a straight line for r = 0)."""
    phi = obs.r * horizon
    if phi == 0.0:
        fwd, left = obs.u * horizon, obs.v * horizon
    else:
        sin_phi, vers = math.sin(phi), 1.0 - math.cos(phi)
        fwd = (obs.u * sin_phi - obs.v * vers) / obs.r
        left = (obs.u * vers + obs.v * sin_phi) / obs.r
    c, s = math.cos(obs.yaw), math.sin(obs.yaw)
    return obs.x + c * fwd - s * left, obs.y + s * fwd + c * left, obs.yaw + phi


class PurePursuit:
    """A :class:`~vehicle_sim.control.interface.Controller` of the steering channel only."""

    def __init__(
        self,
        path: Path,
        params: PurePursuitParams,
        *,
        wheelbase: float,
        rear: float,
        max_steering_angle: float,
        name: str = 'path_follower',
    ) -> None:
        self.path, self.params, self.name = path, params, name
        self.wheelbase, self.rear, self.max_steer = wheelbase, rear, max_steering_angle
        self.hint: int | None = None

    def reset(self) -> None:
        """Forget the segment found last (the next projection searches the whole path)."""
        self.hint = None

    def update(self, obs: Observation) -> ControlOutput:
        """Steering angle [rad] toward the lookahead point; drive and brake left NaN.

        Raises:
            SimulationError: No finite steer (the pose so far off the path that the geometry
                overflows, or the goal point on the rear axle): never NaN, "not commanding"."""
        p = self.params
        x, y, yaw = obs.x, obs.y, obs.yaw
        if p.prediction_time > 0.0:
            x, y, yaw = predicted_pose(obs, p.prediction_time)
        c, s = math.cos(yaw), math.sin(yaw)
        rx, ry = x - self.rear * c, y - self.rear * s
        near = self.path.project(rx, ry, self.hint)
        self.hint = near.segment
        lookahead = max(p.min_lookahead, p.preview_time * abs(obs.u))
        gx, gy = self.path.point_at(near.s + lookahead)
        dx, dy = gx - rx, gy - ry
        alpha = math.atan2(dy * c - dx * s, dx * c + dy * s)  # bearing in the body frame
        distance = math.hypot(dx, dy)
        steer = math.nan
        if distance > 0.0:
            steer = math.atan(self.wheelbase * pursuit_curvature(alpha, distance))
        if not math.isfinite(steer):
            # NaN would read as "not commanding": the events' steer would silently stay on.
            raise SimulationError(
                f'no finite steer toward the goal point ({gx!r}, {gy!r}) {lookahead:g} m ahead '
                f'on the path from the rear axle at ({rx!r}, {ry!r})'
            )
        return ControlOutput(steering_angle=min(max(steer, -self.max_steer), self.max_steer))
