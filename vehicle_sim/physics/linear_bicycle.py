"""Linear 2-DOF bicycle model at constant forward speed (seed document 001, model 1).

States x = [v, r]: lateral velocity v [m/s] (body y, left) and yaw rate r [rad/s] (z up); input
delta [rad] front steer angle (positive turns left); forward speed u [m/s] > 0 constant.
Axle forces (linear tyres, small angles)::

    Fyf = Cf (delta - (v + a r) / u),   Fyr = Cr (-(v - b r) / u)
    m (v' + u r) = Fyf + Fyr,           Izz r' = a Fyf - b Fyr
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from vehicle_sim.errors import ParameterError
from vehicle_sim.physics.checks import check_range


@dataclass(frozen=True)
class HandlingVehicle:
    """Parameters of the linear bicycle model (document 001's parameter table).

    m [kg] mass; izz [kg m^2] yaw inertia; a, b [m] CG to front / rear axle; cf, cr [N/rad]
    cornering stiffness per axle; h [m] CG height; track [m] track width. h and track do not
    enter the linear model (no load transfer); they are kept for the load-transfer models.
    All must be positive and finite.
    """

    m: float
    izz: float
    a: float
    b: float
    cf: float
    cr: float
    h: float
    track: float

    def __post_init__(self) -> None:
        for name, high in (
            ('m', 1.0e6),
            ('izz', 1.0e8),
            ('a', 50.0),
            ('b', 50.0),
            ('cf', 1.0e8),
            ('cr', 1.0e8),
            ('h', 10.0),
            ('track', 10.0),
        ):
            check_range('HandlingVehicle', name, getattr(self, name), 0.0, high, low_open=True)

    @property
    def wheelbase(self) -> float:
        """L = a + b [m]."""
        return self.a + self.b


VEHICLE_1 = HandlingVehicle(
    m=2000.0, izz=3650.0, a=1.35, b=1.85, cf=85.0e3, cr=75.0e3, h=1.0, track=1.8
)
"""Document 001, vehicle 1.

h = 1 m as the report's Matlab appendix sets it for vehicle 1 (``h = 1;`` in each of its
vehicle-1 listings, ``h = 0.5;`` in vehicle 2's); its parameter table, garbled, shows a single
0.5 m, vehicle 2's. Model 1 never uses h; model 3's lateral load transfer does. Track 1.8 m
agrees in table and code.
"""

VEHICLE_2 = HandlingVehicle(
    m=1150.0, izz=1200.0, a=1.05, b=1.15, cf=120.0e3, cr=140.0e3, h=0.5, track=2.0
)
"""Document 001, vehicle 2 (h = 0.5 m and track 2.0 m in both table and Matlab appendix)."""


def _check_speed(u: float) -> None:
    check_range('linear_bicycle', 'u', u, 0.0, 1.0e3, low_open=True)


def state_space(
    vehicle: HandlingVehicle, u: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(A [2x2], B [2]) of x' = A x + B delta for x = [v, r] at forward speed u [m/s] > 0."""
    _check_speed(u)
    m, izz, a, b, cf, cr = vehicle.m, vehicle.izz, vehicle.a, vehicle.b, vehicle.cf, vehicle.cr
    mat_a = np.array(
        [
            [-(cf + cr) / (m * u), (b * cr - a * cf) / (m * u) - u],
            [(b * cr - a * cf) / (izz * u), -(a * a * cf + b * b * cr) / (izz * u)],
        ]
    )
    vec_b = np.array([cf / m, a * cf / izz])
    return mat_a, vec_b


def understeer_gradient(vehicle: HandlingVehicle) -> float:
    """K = m/L (b/Cf - a/Cr) [rad/(m/s^2)]; > 0 understeer, < 0 oversteer."""
    return vehicle.m / vehicle.wheelbase * (vehicle.b / vehicle.cf - vehicle.a / vehicle.cr)


def steady_state_yaw_gain(vehicle: HandlingVehicle, u: float) -> float:
    """r/delta = u / (L + K u^2) [1/s] at forward speed u [m/s].

    Raises ParameterError at or above the critical speed of an oversteering vehicle, where no
    stable steady state exists.
    """
    _check_speed(u)
    den = vehicle.wheelbase + understeer_gradient(vehicle) * u * u
    if den <= 0.0:
        raise ParameterError(
            f'steady_state_yaw_gain: u = {u!r} m/s is at or above the critical speed '
            f'{critical_speed(vehicle)!r} m/s; no stable steady state'
        )
    return u / den


def characteristic_speed(vehicle: HandlingVehicle) -> float | None:
    """sqrt(L/K) [m/s] of an understeering vehicle (yaw gain peaks there); None otherwise."""
    k = understeer_gradient(vehicle)
    return math.sqrt(vehicle.wheelbase / k) if k > 0.0 else None


def critical_speed(vehicle: HandlingVehicle) -> float | None:
    """sqrt(-L/K) [m/s] of an oversteering vehicle (unstable above it); None otherwise."""
    k = understeer_gradient(vehicle)
    return math.sqrt(-vehicle.wheelbase / k) if k < 0.0 else None


class StepResponse(NamedTuple):
    """Step-steer response samples: t [s], v [m/s], r [rad/s], ay [m/s^2] (ay = v' + u r)."""

    t: npt.NDArray[np.float64]
    v: npt.NDArray[np.float64]
    r: npt.NDArray[np.float64]
    ay: npt.NDArray[np.float64]


def _discretise(
    mat_a: npt.NDArray[np.float64], vec_b: npt.NDArray[np.float64], tau: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Exact zero-order-hold (Ad, Bd) over tau [s], from expm of the augmented [[A, B], [0, 0]]."""
    from scipy.linalg import expm  # here, not above: loading a vehicle needs no scipy

    aug = np.zeros((3, 3))
    aug[:2, :2] = mat_a
    aug[:2, 2] = vec_b
    phi = expm(aug * tau)
    return phi[:2, :2], phi[:2, 2]


def simulate_step_steer(
    vehicle: HandlingVehicle,
    u: float,
    delta: float,
    t_step: float,
    duration: float,
    dt: float,
) -> StepResponse:
    """Response from rest to delta(t) = delta [rad] for t >= t_step [s], else 0, over 0..duration.

    Exact for this piecewise-constant input: the first sample after the step is propagated from
    t_step by the exact discretisation over the partial interval, later samples by the exact
    zero-order-hold recursion x[k+1] = Ad x[k] + Bd delta (scipy.linalg.expm), so there is no
    integration error at any dt, even when t_step is not a multiple of dt.

    Args:
        vehicle: The linear bicycle.
        u: Forward speed [m/s].
        delta: Steer step [rad].
        t_step: Time of the step [s].
        duration: Length of the run [s].
        dt: Sample spacing [s].

    Returns:
        t [s], v [m/s], r [rad/s], ay [m/s^2].

    Raises:
        ParameterError: A time, the steer or the sample count is out of range."""
    check_range('simulate_step_steer', 'dt', dt, 0.0, 10.0, low_open=True)
    check_range('simulate_step_steer', 'duration', duration, 0.0, 1.0e5)
    check_range('simulate_step_steer', 't_step', t_step, 0.0, 1.0e5)
    check_range('simulate_step_steer', 'delta', delta, -1.0, 1.0)
    n = int(math.floor(duration / dt + 1e-9)) + 1
    if n > 10_000_000:
        raise ParameterError(f'simulate_step_steer: duration/dt gives {n} samples; max 1e7')
    mat_a, vec_b = state_space(vehicle, u)
    ad, bd = _discretise(mat_a, vec_b, dt)
    t = np.arange(n, dtype=float) * dt
    x = np.zeros((n, 2))
    steer = np.where(t >= t_step, delta, 0.0)
    started = np.flatnonzero(t >= t_step)
    if started.size:
        k0 = int(started[0])
        _, bd0 = _discretise(mat_a, vec_b, float(t[k0] - t_step))
        x[k0] = bd0 * delta
        for k in range(k0, n - 1):
            x[k + 1] = ad @ x[k] + bd * delta
    xdot = x @ mat_a.T + np.outer(steer, vec_b)
    ay = xdot[:, 0] + u * x[:, 1]
    return StepResponse(t=t, v=x[:, 0], r=x[:, 1], ay=ay)
