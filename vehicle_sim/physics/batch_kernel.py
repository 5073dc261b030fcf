"""The batch engine's compiled step: :func:`~vehicle_sim.physics.fused.run_chunk` and the
one-tyre brush axle's :meth:`~vehicle_sim.physics.wheel.Axle.step` as numba kernels over
scalars, looping over a block's cases and each case's steps.

The same float operations in the same order as the scalar code, written as the same Python
expressions (numba compiles them without fast-math: no reassociation, no fused multiply-add),
so each case's rows equal the scalar runner's bit for bit. The axle is the reference step with
every branch (off the ground, regularised slip near a standing wheel, full sliding, a dropped
Jacobian, the force bounded after a large wheel-speed change), which the fused loop's inlined
brush kernel equals on its common path. ``math.cos``, ``math.sin``, ``math.atan2`` and
``math.sqrt`` are the C library's, as CPython's; ``math.hypot`` is CPython's own algorithm,
ported in :func:`hypot` (numba's differs in the last bit).

Compiled on first use and cached on disk (numba's ``cache=True``: beside this file, else in
``NUMBA_CACHE_DIR`` or the user's cache directory). Importing this module imports numba: only
:mod:`vehicle_sim.physics.batch` does, when a batch runs.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .wheel import LINEARISATION_CHECK

#: Columns of a case's constants (:data:`PARAMS` order): the chassis of
#: :class:`~vehicle_sim.physics.fused.Plan` and both tyres (front, then rear).
CHASSIS = (
    'dt', 'mass', 'izz', 'a', 'b', 'h', 'track_wheelbase', 'wheelbase', 'weight_sin',
    'weight_cos', 'g_sin', 'static_front', 'drag', 'h_air', 'drive_front', 'drive_rear',
    'brake_front', 'brake_rear',
)  # fmt: skip
TYRE = ('radius', 'v_eps', 'c_z', 'mu', 'two_cp', 'diameter', 'inertia', 'offset')
PARAMS = CHASSIS + tuple(f'front_{n}' for n in TYRE) + tuple(f'rear_{n}' for n in TYRE)
FRONT, REAR = len(CHASSIS), len(CHASSIS) + len(TYRE)  # first column of each tyre
#: A case's step branches (:data:`FLAGS` order, 0 or 1): as the fused loop's Plan.
FLAGS = ('linear', 'holds_speed', 'load_transfer', 'lateral')
#: A case's state at step 0 (:data:`START` order).
START = ('u', 'v', 'r', 'x', 'y', 'yaw', 'ax', 'ay', 'omega_front', 'omega_rear')
_SPLIT = 134217729.0  # 2**27 + 1: Veltkamp's constant
_DBL_MIN = 2.2250738585072014e-308
_CHECK = LINEARISATION_CHECK


@njit(cache=True, error_model='numpy')
def _square(x: float) -> tuple[float, float]:
    """x * x and its exact rounding error (Dekker's product: the error CPython's fma gives)."""
    p = x * x
    c = _SPLIT * x
    hi = c - (c - x)
    lo = x - hi
    return p, ((hi * hi - p) + (hi + hi) * lo) + lo * lo


@njit(cache=True, error_model='numpy')
def _norm(x: float, y: float, biggest: float) -> float:
    """CPython's ``vector_norm`` of (x, y) >= 0, biggest = max(x, y) normal and finite."""
    scale = math.ldexp(1.0, -math.frexp(biggest)[1])
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for term in (x, y):
        pr_hi, pr_lo = _square(term * scale)
        sm_hi = csum + pr_hi
        frac2 += (csum - sm_hi) + pr_hi
        csum = sm_hi
        frac1 += pr_lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    sq, err = _square(h)
    sm_hi = csum - sq  # dl_fast_sum(csum, -h * h)
    frac2 += (csum - sm_hi) - sq
    frac1 -= err
    rest = sm_hi - 1.0 + (frac1 + frac2)
    h += rest / (2.0 * h)
    return h / scale


@njit(cache=True, error_model='numpy')
def hypot(x: float, y: float) -> float:
    """``math.hypot(x, y)`` bit for bit (CPython's ``math_hypot`` of two numbers)."""
    x, y = abs(x), abs(y)
    if math.isinf(x) or math.isinf(y):
        return math.inf
    if math.isnan(x) or math.isnan(y):
        return math.nan
    biggest = y if y > x else x
    if biggest == 0.0:
        return 0.0
    if math.frexp(biggest)[1] < -1023:  # subnormal: scaled to normal numbers first
        return _DBL_MIN * _norm(x / _DBL_MIN, y / _DBL_MIN, biggest / _DBL_MIN)
    return _norm(x, y, biggest)


@njit(cache=True, error_model='numpy')
def evaluate(
    t: np.ndarray, vx: float, vsy: float, fz: float, omega: float
) -> tuple[float, float, float, float, float, float]:
    """:meth:`~vehicle_sim.physics.brush.BrushTyre.evaluate` of the tyre in ``t`` (a case's
    tyre columns, :data:`TYRE` order): fx, fy [N], mz [N m], kappa, alpha [rad], dfx/domega."""
    radius, v_eps = t[0], t[1]
    vr = radius * omega
    vsx = vx - vr
    alpha = math.atan2(-vsy, vx)
    abs_vx = abs(vx)
    kappa = -vsx / (v_eps if v_eps > abs_vx else abs_vx)  # max(abs(vx), v_eps)
    mu_fz = t[3] * fz
    if not mu_fz > 0.0:
        return 0.0, 0.0, 0.0, kappa, alpha, 0.0
    abs_vr = abs(vr)
    regularised = abs_vr < v_eps
    vr_n = v_eps if regularised else abs_vr
    sx = -vsx / vr_n
    sy = -vsy / vr_n
    s = hypot(sx, sy)
    rho = fz / t[2]
    rho = radius if radius < rho else rho  # min(fz / c_z, radius)
    a2 = rho * (t[5] - rho)
    theta = t[4] * a2 / (3.0 * mu_fz)
    lam = theta * s
    if lam < 1.0:
        g = 3.0 * mu_fz * theta * (1.0 - lam + lam * lam / 3.0)
        dg_ds = 3.0 * mu_fz * theta * theta * (2.0 * lam / 3.0 - 1.0)
        one_minus = 1.0 - lam
        mz = -mu_fz * math.sqrt(a2) * theta * sy * one_minus * one_minus * one_minus
    else:
        g = mu_fz / s
        dg_ds = -mu_fz / (s * s)
        mz = 0.0
    if regularised:
        dsx, dsy = 1.0 / v_eps, 0.0
    else:
        inv = (1.0 if vr > 0.0 else -1.0) / (vr * vr)
        dsx, dsy = vx * inv, vsy * inv
    ds = (sx * dsx + sy * dsy) / s if s > 0.0 else 0.0
    dfx_dvr = g * dsx + sx * dg_ds * ds
    return g * sx, g * sy, mz, kappa, alpha, dfx_dvr * radius


@njit(cache=True, error_model='numpy')
def wheel_step(
    t: np.ndarray, omega: float, fx: float, dfx: float, drive: float, resist: float, dt: float
) -> float:
    """:func:`~vehicle_sim.physics.wheel.wheel_step`: omega dt [s] later [rad/s]."""
    radius, inertia = t[0], t[6]
    jac = -radius * dfx / inertia
    if jac > 0.0 or not math.isfinite(jac):
        jac = 0.0
    den = 1.0 - dt * jac
    free = omega + dt * (drive - fx * radius) / (inertia * den)
    hold = dt * resist / (inertia * den)
    if abs(free) <= hold:
        return 0.0
    return free - math.copysign(hold, free)


@njit(cache=True, error_model='numpy')
def axle_step(
    t: np.ndarray, vx: float, vsy: float, fz: float, drive: float, brake: float, omega: float,
    dt: float,
) -> tuple[float, float, float, float, float, float]:  # fmt: skip
    """:meth:`~vehicle_sim.physics.wheel.Axle.step` of a one-tyre brush axle (tyre columns
    ``t``): fx (the step's force), fy [N], mz [N m], kappa, alpha [rad], omega dt [s] later."""
    fx0, fy, mz, kappa, alpha, dfx = evaluate(t, vx, vsy, fz, omega)
    load = fz if fz > 0.0 else 0.0
    resist = brake + load * t[7]
    omega_next = wheel_step(t, omega, fx0, dfx, drive, resist, dt)
    change = dfx * (omega_next - omega)
    fx = fx0 + change
    if abs(change) > _CHECK * load:  # bounded between the start and the true end force
        end = evaluate(t, vx, vsy, fz, omega_next)[0]
        low = end if end < fx0 else fx0  # min(fx0, end)
        high = end if end > fx0 else fx0  # max(fx0, end)
        bounded = low if low > fx else fx  # max(fx, low)
        bounded = high if high < bounded else bounded  # min(..., high)
        if bounded != fx:
            fx = bounded
            omega_next = wheel_step(t, omega, fx, 0.0, drive, resist, dt)
    return fx, fy, mz, kappa, alpha, omega_next


@njit(cache=True, error_model='numpy')
def run_case(
    p: np.ndarray, flags: np.ndarray, start: np.ndarray, changes: np.ndarray,
    values: np.ndarray, out: np.ndarray,
) -> bool:  # fmt: skip
    """One case's rows (``out``: steps, columns of :data:`~vehicle_sim.physics.step.COLUMNS`)
    as :func:`~vehicle_sim.physics.fused.run_chunk` steps them; False at the first row that is
    not finite (the rows from it on are not written).

    Args:
        p: The case's constants (:data:`PARAMS`).
        flags: Its step branches (:data:`FLAGS`).
        start: Its state at step 0 (:data:`START`).
        changes: The steps where its commands change, ascending, the first 0.
        values: Its commands from each of those steps on (steer [rad], drive, brake [N m]).
        out: Its rows."""
    u, v, r, x, y, yaw, ax, ay, omega_f, omega_r = start
    dt, m, izz, a, b, h, track_l, wheelbase, weight_sin, weight_cos, g_sin = p[:11]
    static_front, cd, h_air = p[11], p[12], p[13]
    linear, holds, transfer_on, lateral = flags[0] != 0, flags[1] != 0, flags[2] != 0, flags[3] != 0
    front, rear = p[FRONT:REAR], p[REAR:]
    fz1, fz2, dfz1, dfz2 = static_front, weight_cos - static_front, 0.0, 0.0
    delta = drive = brake = d_front = d_rear = b_front = b_rear = c = s = 0.0
    change = 0
    for k in range(len(out)):
        if change < len(changes) and changes[change] == k:  # fused's _terms
            delta, drive, brake = values[change, 0], values[change, 1], values[change, 2]
            d_front, d_rear, b_front, b_rear = drive * p[14], drive * p[15], brake * p[16], brake * p[17]
            c, s = (0.0, 0.0) if linear else (math.cos(delta), math.sin(delta))
            change += 1
        drag = cd * u * abs(u)
        if transfer_on:
            fz1 = static_front - (h * (m * ax + weight_sin) + drag * h_air) / wheelbase
            fz2 = weight_cos - fz1
        if lateral:
            roll = m * ay * h / track_l
            dfz1, dfz2 = -roll * b, -roll * a
        vy1 = v + a * r
        if linear:
            vx1, vsy1 = u, vy1 - u * delta
        else:
            vx1, vsy1 = u * c + vy1 * s, -u * s + vy1 * c
        fxf, fyf, mzf, kf, af, nf = axle_step(front, vx1, vsy1, fz1, d_front, b_front, omega_f, dt)
        fxr, fyr, mzr, kr, ar, nr = axle_step(rear, u, v - b * r, fz2, d_rear, b_rear, omega_r, dt)
        fx1, fy1 = (fxf, fyf) if linear else (fxf * c - fyf * s, fxf * s + fyf * c)
        ay = (fy1 + fyr) / m
        if holds:
            u_dot, ax = 0.0, -v * r
        else:
            ax = (fx1 + fxr - drag) / m - g_sin
            u_dot = ax + v * r
        v_dot = ay - u * r
        r_dot = (a * fy1 - b * fyr + mzf + mzr) / izz
        if not _row(out[k], k * dt, (u, v, r, ax, ay, x, y, yaw, af, ar, kf, kr, omega_f, omega_r),
                    (fxf, fyf, fz1, mzf, fxr, fyr, fz2, mzr, delta, drive, brake, dfz1, dfz2)):
            return False
        cos_y, sin_y = math.cos(yaw), math.sin(yaw)
        x += dt * (u * cos_y - v * sin_y)  # (the old u, v, r: they change below)
        y += dt * (u * sin_y + v * cos_y)
        yaw += dt * r
        u, v, r = u + dt * u_dot, v + dt * v_dot, r + dt * r_dot
        omega_f, omega_r = nf, nr
    return True


@njit(cache=True, error_model='numpy')
def _row(row: np.ndarray, t: float, first: tuple, second: tuple) -> bool:  # type: ignore[type-arg]
    """Writes a row (t, then ``first`` and ``second``, the order of COLUMNS); whether all of
    it is finite (a sum in a tree: NaN or inf anywhere makes it non-finite)."""
    row[0] = t
    total = 0.0
    for i in range(14):
        row[1 + i] = first[i]
        total += first[i] * 0.0
    for i in range(13):
        row[15 + i] = second[i]
        total += second[i] * 0.0
    return total == 0.0


@njit(cache=True, error_model='numpy')
def run_block(
    params: np.ndarray, flags: np.ndarray, starts: np.ndarray, rows: np.ndarray,
    offsets: np.ndarray, changes: np.ndarray, values: np.ndarray, out: np.ndarray,
    finite: np.ndarray,
) -> None:  # fmt: skip
    """Every case of a block: case i's rows into ``out[i, :rows[i]]``, ``finite[i]`` whether
    they all are (its commands: ``changes``, ``values`` from ``offsets[i]`` to
    ``offsets[i + 1]``).

    Args:
        params: (cases, PARAMS) constants.
        flags: (cases, FLAGS) step branches.
        starts: (cases, START) states at step 0.
        rows: (cases,) rows of each case.
        offsets: (cases + 1,) each case's first command change.
        changes: Steps where the commands change.
        values: The commands from each change on.
        out: (cases, most rows, COLUMNS) the rows.
        finite: (cases,) out: whether each case's rows are finite."""
    for i in range(len(rows)):
        lo, hi = offsets[i], offsets[i + 1]
        finite[i] = run_case(params[i], flags[i], starts[i], changes[lo:hi], values[lo:hi],
                             out[i, : rows[i]])  # fmt: skip
