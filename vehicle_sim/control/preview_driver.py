"""Lateral control by optimal preview (MacAdam 1980): the steer that best brings the car onto the
path over a preview window, predicted by the vehicle's linear 2-DOF model.

Model (:mod:`vehicle_sim.physics.linear_bicycle`): the linear single track at the observed
forward speed u, its cornering stiffnesses Cf, Cr the tyres' slopes at the static loads
(:func:`vehicle_sim.vehicle.linear_model`), with the pose in the frame of the car at the tick
(small angles): z = [Y, psi, v, r], Y' = v + u psi, psi' = r, and the 2-DOF equations for v, r
with a constant front steer delta over the window. The previewed point is the rear axle
(Y - b psi), as the ISO 3888-2 optimal line is the rear axle's path (:mod:`vehicle_sim.tracks`).

Reference: N points tau_i = i T / N (T the ``preview_time``), the path point at arc length
s_r + u tau_i past the rear axle's nearest path point s_r, its lateral offset e_i from the car's
current heading line (odom frame rotated into the body frame). The prediction is
Y_r(tau_i) = f_i + g_i delta: f the free response from the observed v, r (delta = 0), g the
response to a unit steer step (both from the exact discretisation of the model over T / N:
the matrix exponential by scaling and squaring of its Taylor series, :func:`expm_small`). The
steer minimises the preview cost

    J(delta) = sum_i (e_i - f_i - g_i delta)^2,   so   delta* = sum g_i (e_i - f_i) / sum g_i^2

(MacAdam, "Application of an optimal preview control for simulation of closed-loop automobile
driving", IEEE Trans. SMC 11 (6), 1981: the single-input, constant-steer case). Then two limits:
the tyre limit, the front slip angle alpha_f = delta - (v + a r) / u kept within
``slip_limit`` times the slip angle of the front axle's peak lateral force
(:func:`vehicle_sim.vehicle.peak_slip_angle`; past it more steer gives less force, and the
linear model, which knows no peak, would ask for it), and the vehicle's steer limit.

Deterministic: the answer is a function of the tick's observation (and the path's projection
cursor, a search hint that does not change the answer); no time, no randomness. No BLAS, whose
products may round differently by CPU, library and thread count: every product and sum is
numpy's elementwise arithmetic in an order fixed by the shapes (:func:`matmul_fixed`), so the
same bits on any x86-64 machine whatever ``OPENBLAS_NUM_THREADS``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import SimulationError
from ..physics.linear_bicycle import HandlingVehicle, state_space
from ..tracks.path import Path
from .interface import ControlOutput, Observation

FloatArray = NDArray[np.float64]
MIN_MODEL_SPEED = 1.0  # [m/s] the model's u is at least this (its matrices divide by u)
TAYLOR_ORDER = 12  # terms of the exponential's series, of a matrix scaled to norm <= 1/2
"""Truncation error (1/2)^13 / 13! < 2e-14 relative; scipy.linalg.expm (Pade, LAPACK) gives the
same to 1e-14 but took 4-20 ms a call here under load (its solver's threads), the series in
numpy takes tens of microseconds."""
_COEFFS = np.array(
    [
        [1.0 / math.factorial(4 * j + i) if 4 * j + i <= TAYLOR_ORDER else 0.0 for i in range(4)]
        for j in range(TAYLOR_ORDER // 4 + 1)
    ]
)  # [j, i]: 1 / (4 j + i)!, the series' coefficient of X^i in block j (0 past the order)


def matmul_fixed(a: FloatArray, b: FloatArray) -> FloatArray:
    """``a @ b`` (stacks broadcast as ``@`` does) without BLAS: the products a[..., i, k]
    b[..., k, j] summed over k by :func:`numpy.add.reduce`, which adds fewer than 8 terms one
    after the other (k = 0, 1, ...) and more in its fixed pairwise blocks. IEEE products and
    sums in an order set by the shapes alone, so the same bits whatever BLAS library, thread
    count or x86-64 CPU (a BLAS kernel's blocking and fused multiply-adds depend on the CPU and
    on how the work is split over threads). For the controllers' small matrices only: it forms
    every product, (..., n, k, m) of them."""
    out: FloatArray = np.add.reduce(a[..., :, :, None] * b[..., None, :, :], axis=-2)
    return out


def expm_small(mat: FloatArray) -> FloatArray:
    """exp(mat) of a small square matrix: the Taylor series of X = mat / 2^s (infinity norm at
    most 1/2) to :data:`TAYLOR_ORDER` terms, evaluated in blocks of powers of X^4
    (Paterson-Stockmeyer: 5 products), squared s times. Deterministic: every product is
    :func:`matmul_fixed`."""
    norm = float(np.abs(mat).sum(axis=1).max())
    squarings = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    powers = np.empty((5, *mat.shape))  # X^0 .. X^4
    powers[0], powers[1] = np.eye(mat.shape[0]), mat / 2.0**squarings
    powers[2] = matmul_fixed(powers[1], powers[1])
    powers[3:5] = matmul_fixed(powers[1:3], powers[2])
    x4 = powers[4]
    blocks = np.add.reduce(_COEFFS[:, :, None, None] * powers[:4], axis=1)  # sum X^i/(4j + i)!
    total: FloatArray = blocks[-1]
    for block in blocks[-2::-1]:
        total = block + matmul_fixed(x4, total)
    for _ in range(squarings):
        total = matmul_fixed(total, total)
    return total


@dataclass(frozen=True)
class PreviewDriverParams:
    """Preview window ``preview_time`` [s] sampled at ``preview_points`` points; front slip
    angle kept within ``slip_limit`` [-] times the front axle's peak-force slip angle."""

    preview_time: float = 0.3
    preview_points: int = 10
    slip_limit: float = 1.0


def preview_responses(
    model: HandlingVehicle, u: float, horizon: float, points: int
) -> tuple[FloatArray, FloatArray]:
    """(Phi_i (points, 4, 4), Gamma_i (points, 4)) at tau_i = i horizon / points: the state
    z = [Y, psi, v, r] at tau_i is Phi_i z(0) + Gamma_i delta for a constant steer delta [rad]
    (linear 2-DOF model at forward speed u [m/s], body frame of tau = 0).

    Args:
        model: The linear single track.
        u: Forward speed [m/s] (at least :data:`MIN_MODEL_SPEED` is used).
        horizon: Preview time T [s].
        points: Number of preview points N.

    Returns:
        The transition matrices and step responses."""
    powers = step_powers(model, u, horizon / points, points)
    return powers[:, :4, :4], powers[:, :4, 4]


def step_powers(model: HandlingVehicle, u: float, step: float, count: int) -> FloatArray:
    """E^i for i = 1 .. ``count``: E = [[Phi, Gamma], [0, 1]] the exact discretisation of
    z = [Y, psi, v, r] with a constant steer, the steer as a fifth state (so E^i holds Phi_i
    and Gamma_i of :func:`preview_responses`). The powers by doubling: E^(n + i) = E^i E^n for
    the n known, in log2(count) stacked products (:func:`matmul_fixed`).

    Args:
        model: The linear single track.
        u: Forward speed [m/s] (at least :data:`MIN_MODEL_SPEED` is used).
        step: The discretisation step [s].
        count: Number of powers.

    Returns:
        E^1 .. E^count, (count, 5, 5)."""
    mat_a, vec_b = state_space(model, max(u, MIN_MODEL_SPEED))
    full = np.zeros((5, 5))
    full[0, 1], full[0, 2], full[1, 3] = max(u, MIN_MODEL_SPEED), 1.0, 1.0
    full[2:4, 2:4], full[2:4, 4] = mat_a, vec_b
    powers = np.empty((count, 5, 5))
    powers[0], known = expm_small(full * step), 1
    while known < count:
        more = min(known, count - known)
        powers[known : known + more] = matmul_fixed(powers[:more], powers[known - 1])
        known += more
    return powers


class PreviewDriver:
    """A :class:`~vehicle_sim.control.interface.Controller` of the steering channel only."""

    def __init__(
        self,
        path: Path,
        params: PreviewDriverParams,
        *,
        model: HandlingVehicle,
        max_steering_angle: float,
        front_peak_slip: float,
        name: str = 'preview_driver',
    ) -> None:
        """``model``: the vehicle's linear single track; ``front_peak_slip`` [rad]: the slip
        angle of the front axle's peak lateral force."""
        self.path, self.params, self.name, self.model = path, params, name, model
        self.max_steer = max_steering_angle
        self.max_slip = params.slip_limit * front_peak_slip
        self.hint: int | None = None

    def reset(self) -> None:
        """Forget the segment found last (the next projection searches the whole path)."""
        self.hint = None

    def previewed_offsets(self, obs: Observation) -> FloatArray:
        """e_i [m]: the path's lateral offsets at the preview points from the car's heading line
        (body frame of the tick, left positive)."""
        p, b = self.params, self.model.b
        c, s = math.cos(obs.yaw), math.sin(obs.yaw)
        rx, ry = obs.x - b * c, obs.y - b * s
        near = self.path.project(rx, ry, self.hint)
        self.hint = near.segment
        ds = abs(obs.u) * p.preview_time / p.preview_points
        offsets = np.empty(p.preview_points)
        for i in range(p.preview_points):
            px, py = self.path.point_at(near.s + (i + 1) * ds)
            offsets[i] = (py - obs.y) * c - (px - obs.x) * s
        return offsets

    def update(self, obs: Observation) -> ControlOutput:
        """Steering angle [rad] of least preview cost within the tyre and steer limits; drive
        and brake left NaN.

        Raises:
            SimulationError: No finite steer (the pose so far off the path that the geometry
                overflows): never NaN, "not commanding"."""
        p, model = self.params, self.model
        step = p.preview_time / p.preview_points
        powers = step_powers(model, obs.u, step, p.preview_points)
        rows = powers[:, 0] - model.b * powers[:, 1]  # rear axle Y - b psi: C Phi_i, C Gamma_i
        free = rows[:, 2] * obs.v + rows[:, 3] * obs.r  # from v, r (Y = psi = 0 at the tick)
        gain = rows[:, 4]
        error = self.previewed_offsets(obs) - free
        steer = float(np.add.reduce(gain * error) / np.add.reduce(gain * gain))  # fixed order
        centre = (obs.v + model.a * obs.r) / max(obs.u, MIN_MODEL_SPEED)  # delta at alpha_f 0
        steer = min(max(steer, centre - self.max_slip), centre + self.max_slip)
        if not math.isfinite(steer):
            # NaN would read as "not commanding": the events' steer would silently stay on.
            raise SimulationError(
                f'no finite steer at ({obs.x!r}, {obs.y!r}), u = {obs.u!r} m/s: the preview of '
                'the path overflows'
            )
        return ControlOutput(steering_angle=min(max(steer, -self.max_steer), self.max_steer))
