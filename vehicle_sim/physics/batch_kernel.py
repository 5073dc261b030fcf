"""The batch engine's compiled step: :func:`~vehicle_sim.physics.fused.run_chunk` and the
one-tyre brush axle's :meth:`~vehicle_sim.physics.wheel.Axle.step` as numba kernels over
scalars, looping over a block's cases and each case's steps.

The same float operations in the same order as the scalar code (the same expressions, some
blocks in the kernel's own form: conditional expressions, tuples), which numba compiles
without fast-math (no reassociation, no contraction into fused multiply-adds: the one ``fma``
is CPython's own, in hypot's exact squares), so each case's rows equal the scalar runner's
bit for bit. The axle is the reference step with
every branch (off the ground, regularised slip near a standing wheel, full sliding, a dropped
Jacobian, the force bounded after a large wheel-speed change), which the fused loop's inlined
brush kernel equals on its common path. ``math.cos``, ``math.sin``, ``math.atan2`` and
``math.sqrt`` are the C library's, as CPython's; ``math.hypot`` is CPython's own algorithm,
ported in :func:`~vehicle_sim.physics.batch_hypot.hypot` (numba's differs in the last bit).
Every helper is inlined into :func:`run_block` (one loop body: no call, no argument passing and
no reference count per step: the rows are written by :func:`run_block` itself, since an array
handed to an inlined helper is a new reference) but the rare paths (:func:`_forces` again for
a bounded step's end force, hypot outside the normal range), which stay calls to keep the
compile time down. The step's C library calls (the slip angles' ``atan2``, the yaw's ``cos``
and ``sin``) come last, after the next state: every register live across a call is saved and
reloaded, which in the middle of the step lay on the chain of dependent operations from step
to step.

Compiled on first use and cached on disk (numba's ``cache=True``: beside this file, else in
``NUMBA_CACHE_DIR`` or the user's cache directory). Importing this module imports numba: only
:mod:`vehicle_sim.physics.batch` does, when a batch runs.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .batch_hypot import _compiled, _inlined, hypot
from .fused import Plan
from .wheel import LINEARISATION_CHECK

#: A case's step branches (:data:`FLAGS` order, 0 or 1): the fused loop's Plan's.
FLAGS = Plan._fields[1:5]  # linear, holds_speed, load_transfer, lateral
#: Columns of a case's constants (:data:`PARAMS` order): the chassis of
#: :class:`~vehicle_sim.physics.fused.Plan` (its floats, dt first) and both tyres (front,
#: then rear).
CHASSIS = (Plan._fields[0], *Plan._fields[5:22])  # dt, mass, ... brake_rear
TYRE = ('radius', 'v_eps', 'c_z', 'mu', 'two_cp', 'diameter', 'inertia', 'offset')
PARAMS = CHASSIS + tuple(f'front_{n}' for n in TYRE) + tuple(f'rear_{n}' for n in TYRE)
FRONT, REAR = len(CHASSIS), len(CHASSIS) + len(TYRE)  # first column of each tyre
#: A case's state at step 0 (:data:`START` order).
START = ('u', 'v', 'r', 'x', 'y', 'yaw', 'ax', 'ay', 'omega_front', 'omega_rear')
_CHECK = LINEARISATION_CHECK
_EXPONENT = 0x7FF0000000000000  # a float64's exponent bits: all set for inf and NaN
#: Rows stepped between two finiteness checks of them: 64 rows, 14 KB, still in the L1 cache.
CHECKED = 64
Array = NDArray[np.float64]
Ints = NDArray[np.int64]
Floats = tuple[float, ...]  # a tuple of floats (numba's UniTuple): constants, a state, a row


@_inlined
def evaluate(
    t: Floats, vx: float, vsy: float, fz: float, omega: float
) -> tuple[float, float, float, float, float, float]:
    """:meth:`~vehicle_sim.physics.brush.BrushTyre.evaluate`: :func:`_forces` and the slip angle.

    Args:
        t: The tyre's constants (:data:`TYRE` order).
        vx: Wheel-frame longitudinal velocity [m/s].
        vsy: Wheel-frame lateral velocity [m/s].
        fz: Load [N].
        omega: Wheel speed [rad/s].

    Returns:
        fx, fy [N], mz [N m], kappa [-], alpha [rad], dfx/domega [N s/rad]."""
    fx, fy, mz, kappa, dfx = _forces(t, vx, vsy, fz, omega)
    return fx, fy, mz, kappa, math.atan2(-vsy, vx), dfx


@_inlined
def _forces(
    t: Floats, vx: float, vsy: float, fz: float, omega: float
) -> tuple[float, float, float, float, float]:
    """:func:`evaluate` but the slip angle (an ``atan2`` of the inputs, taken at the end of
    the step: see :func:`_step`): fx, fy [N], mz [N m], kappa [-], dfx/domega [N s/rad]."""
    radius, v_eps = t[0], t[1]
    vr = radius * omega
    vsx = vx - vr
    abs_vx = abs(vx)
    kappa = -vsx / (v_eps if v_eps > abs_vx else abs_vx)  # max(abs(vx), v_eps)
    mu_fz = t[3] * fz
    if not mu_fz > 0.0:
        return 0.0, 0.0, 0.0, kappa, 0.0
    abs_vr = abs(vr)
    regularised = abs_vr < v_eps
    vr_n = v_eps if regularised else abs_vr
    sx = -vsx / vr_n
    sy = -vsy / vr_n
    s = hypot(sx, sy)
    rho = fz / t[2]
    rho = radius if radius < rho else rho  # min(fz / c_z, radius)
    a2 = rho * (t[5] - rho)
    three_mu_fz = 3.0 * mu_fz
    theta = t[4] * a2 / three_mu_fz
    lam = theta * s
    if lam < 1.0:  # adhesion and sliding in the patch: G = |F| / |sigma| and its slope
        g_theta, om = three_mu_fz * theta, 1.0 - lam
        g, dg_ds = g_theta * (om + lam * lam / 3.0), g_theta * theta * (2.0 * lam / 3.0 - 1.0)
        mz = -mu_fz * math.sqrt(a2) * theta * sy * om * om * om
    else:  # full sliding: |F| = mu F_z, no aligning moment
        g, dg_ds, mz = mu_fz / s, -mu_fz / (s * s), 0.0
    if regularised:
        dsx, dsy = 1.0 / v_eps, 0.0
    else:
        inv = (1.0 if vr > 0.0 else -1.0) / (vr * vr)
        dsx, dsy = vx * inv, vsy * inv
    ds = (sx * dsx + sy * dsy) / s if s > 0.0 else 0.0
    dfx_dvr = g * dsx + sx * dg_ds * ds
    return g * sx, g * sy, mz, kappa, dfx_dvr * radius


@_compiled
def _end_force(t: Floats, vx: float, vsy: float, fz: float, omega: float) -> float:
    """:func:`evaluate`'s fx [N] (a call, not inlined: only a bounded step needs it)."""
    fx: float = _forces(t, vx, vsy, fz, omega)[0]
    return fx


@_inlined
def wheel_step(
    t: Floats, omega: float, fx: float, dfx: float, drive: float, resist: float, dt: float
) -> float:
    """:func:`~vehicle_sim.physics.wheel.wheel_step`.

    Args:
        t: The tyre's constants (radius, inertia).
        omega: Wheel speed [rad/s].
        fx: Longitudinal tyre force [N].
        dfx: d fx / d omega [N s/rad].
        drive: Drive torque [N m].
        resist: Brake and rolling resistance torque [N m], >= 0.
        dt: Step [s].

    Returns:
        The wheel speed dt later [rad/s]."""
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


@_inlined
def axle_step(
    t: Floats, vx: float, vsy: float, fz: float, drive: float, brake: float, omega: float,
    dt: float,
) -> tuple[float, float, float, float, float, float]:  # fmt: skip
    """:meth:`~vehicle_sim.physics.wheel.Axle.step` of a one-tyre brush axle.

    Args:
        t: The tyre's constants (:data:`TYRE` order).
        vx: Wheel-frame longitudinal velocity [m/s].
        vsy: Wheel-frame lateral velocity [m/s].
        fz: Load [N].
        drive: Drive torque [N m].
        brake: Brake torque [N m], >= 0.
        omega: Wheel speed [rad/s].
        dt: Step [s].

    Returns:
        fx (the step's force), fy [N], mz [N m], kappa [-], alpha [rad], omega dt later
        [rad/s]."""
    fx, fy, mz, kappa, omega_next = _axle(t, vx, vsy, fz, drive, brake, omega, dt)
    return fx, fy, mz, kappa, math.atan2(-vsy, vx), omega_next


@_inlined
def _axle(
    t: Floats, vx: float, vsy: float, fz: float, drive: float, brake: float, omega: float,
    dt: float,
) -> tuple[float, float, float, float, float]:  # fmt: skip
    """:func:`axle_step` but the slip angle: fx, fy [N], mz [N m], kappa [-], omega dt later
    [rad/s]."""
    fx0, fy, mz, kappa, dfx = _forces(t, vx, vsy, fz, omega)
    load = fz if fz > 0.0 else 0.0
    resist = brake + load * t[7]
    omega_next = wheel_step(t, omega, fx0, dfx, drive, resist, dt)
    change = dfx * (omega_next - omega)
    fx = fx0 + change
    if abs(change) > _CHECK * load:  # bounded between the start and the true end force
        end = _end_force(t, vx, vsy, fz, omega_next)
        low = end if end < fx0 else fx0  # min(fx0, end)
        high = end if end > fx0 else fx0  # max(fx0, end)
        bounded = low if low > fx else fx  # max(fx, low)
        bounded = high if high < bounded else bounded  # min(..., high)
        if bounded != fx:
            fx = bounded
            omega_next = wheel_step(t, omega, fx, 0.0, drive, resist, dt)
    return fx, fy, mz, kappa, omega_next


@_inlined
def _terms(p: Floats, flags: tuple[bool, ...], cmd: Array) -> Floats:
    """What a command gives every step it holds (fused's ``_terms``): steer [rad], drive,
    brake, the axles' drive and brake torques [N m] (front, rear, front, rear), cos and sin of
    the steer (0.0 for the linear chassis, ``flags[0]``)."""
    delta, drive, brake = cmd[0], cmd[1], cmd[2]
    c, s = (0.0, 0.0) if flags[0] else (math.cos(delta), math.sin(delta))
    return delta, drive, brake, drive * p[14], drive * p[15], brake * p[16], brake * p[17], c, s


@_inlined
def _step(
    p: Floats, flags: tuple[bool, ...], tyres: tuple[Floats, Floats], cmd: Floats, st: Floats,
    k: int,
) -> tuple[Floats, Floats]:  # fmt: skip
    """Step k of :func:`~vehicle_sim.physics.fused.run_chunk` from the state ``st`` (u, v, r,
    x, y, yaw, ax, ay, omega front, rear, fz1, fz2, dfz1, dfz2) under the command terms
    ``cmd`` (:func:`_terms`): the next state and its row (the order of COLUMNS). ``p``: the chassis
    constants, ``flags`` the branches, ``tyres`` (front, rear) the tyres' (tuples, not
    arrays: an array view per step would cost a reference count)."""
    u, v, r, x, y, yaw, ax, ay, omega_f, omega_r, fz1, fz2, dfz1, dfz2 = st
    dt, m, izz, a, b, h, track_l, wheelbase, weight_sin, weight_cos, g_sin = p[:11]
    delta, drive, brake, d_front, d_rear, b_front, b_rear, c, s = cmd
    linear = flags[0]
    drag = p[12] * u * abs(u)
    if flags[2]:  # longitudinal load transfer from the memorised ax
        fz1 = p[11] - (h * (m * ax + weight_sin) + drag * p[13]) / wheelbase
        fz2 = weight_cos - fz1
    if flags[3]:  # lateral load transfer from the memorised ay (else dfz stays +0.0)
        roll = m * ay * h / track_l
        dfz1, dfz2 = -roll * b, -roll * a
    vy1 = v + a * r  # the front wheel's frame: the steer rotates it unless linear
    vx1 = u if linear else u * c + vy1 * s
    vsy1 = vy1 - u * delta if linear else -u * s + vy1 * c
    vsy2 = v - b * r
    fxf, fyf, mzf, kf, nf = _axle(tyres[0], vx1, vsy1, fz1, d_front, b_front, omega_f, dt)
    fxr, fyr, mzr, kr, nr = _axle(tyres[1], u, vsy2, fz2, d_rear, b_rear, omega_r, dt)
    fx1, fy1 = (fxf, fyf) if linear else (fxf * c - fyf * s, fxf * s + fyf * c)
    ax = -v * r if flags[1] else (fx1 + fxr - drag) / m - g_sin  # flags[1]: u held
    u_dot = 0.0 if flags[1] else ax + v * r
    ay = (fy1 + fyr) / m
    v_dot, r_dot = ay - u * r, (a * fy1 - b * fyr + mzf + mzr) / izz
    r_old = r
    u_old, v_old, yaw_old = u, v, yaw
    yaw += dt * r
    u, v, r = u + dt * u_dot, v + dt * v_dot, r + dt * r_dot
    # The C library's calls last, after the next state: their inputs and outputs are off the
    # chain of dependent operations from step to step, and every register live across a call
    # is saved and reloaded (on that chain when the calls were in the middle of the step).
    af, ar = math.atan2(-vsy1, vx1), math.atan2(-vsy2, u_old)
    cos_y, sin_y = math.cos(yaw_old), math.sin(yaw_old)
    row = (k * dt, u_old, v_old, r_old, ax, ay, x, y, yaw_old, af, ar, kf, kr, omega_f, omega_r,
           fxf, fyf, fz1, mzf, fxr, fyr, fz2, mzr, delta, drive, brake, dfz1, dfz2)  # fmt: skip
    x += dt * (u_old * cos_y - v_old * sin_y)
    y += dt * (u_old * sin_y + v_old * cos_y)
    return (u, v, r, x, y, yaw, ax, ay, nf, nr, fz1, fz2, dfz1, dfz2), row


@_inlined
def _first(p: Floats, start: Array) -> Floats:
    """The state of :func:`_step` at step 0: ``start`` and the loads without transfer."""
    u, v, r, x, y, yaw, ax, ay, omega_f, omega_r = start
    return u, v, r, x, y, yaw, ax, ay, omega_f, omega_r, p[11], p[9] - p[11], 0.0, 0.0


@_compiled
def run_block(
    params: Array, flags: Ints, starts: Array, rows: Ints, offsets: Ints, changes: Ints,
    values: Array, out: Array, finite: NDArray[np.bool_],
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
    width = out.shape[2]
    for i in range(len(rows)):
        pc, tyres, fl = _constants(params[i], flags[i])
        st, case_rows = _first(pc, starts[i]), out[i]
        bits = case_rows.reshape(-1).view(np.int64)
        change, last = offsets[i], offsets[i + 1]
        cmd = _terms(pc, fl, values[change])
        finite[i] = True
        for first in range(0, rows[i], CHECKED):
            end = min(first + CHECKED, rows[i])
            for k in range(first, end):
                if change < last and changes[change] == k:
                    cmd = _terms(pc, fl, values[change])
                    change += 1
                st, row = _step(pc, fl, tyres, cmd, st, k)
                o = case_rows  # (written here: an array passed to an inlined function is a
                # new reference, taken and dropped every step, two atomic operations)
                (o[k, 0], o[k, 1], o[k, 2], o[k, 3], o[k, 4], o[k, 5], o[k, 6], o[k, 7], o[k, 8],
                 o[k, 9], o[k, 10], o[k, 11], o[k, 12], o[k, 13], o[k, 14], o[k, 15], o[k, 16],
                 o[k, 17], o[k, 18], o[k, 19], o[k, 20], o[k, 21], o[k, 22], o[k, 23], o[k, 24],
                 o[k, 25], o[k, 26], o[k, 27]) = row  # fmt: skip
            if not _finite(bits[first * width : end * width]):
                finite[i] = False  # the scalar runner steps it again: no need to go on
                break


@_inlined
def _finite(bits: Ints) -> bool:
    """Whether every float64 of ``bits`` (their bits) is finite: none has every exponent bit
    set (counted on the integers, which the compiler vectorises: read by index, a contiguous
    load; ``for b in bits`` followed the array's stride, a gather, 8 times slower)."""
    bad = 0
    for j in range(len(bits)):
        bad += (bits[j] & _EXPONENT) == _EXPONENT
    return bad == 0


@_inlined
def _constants(p: Array, f: Ints) -> tuple[Floats, tuple[Floats, Floats], tuple[bool, ...]]:
    """A case's constants as tuples: the chassis (:data:`CHASSIS`), the tyres (front, rear:
    :data:`TYRE`) and the branches (:data:`FLAGS`, as booleans)."""
    chassis = (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11],
               p[12], p[13], p[14], p[15], p[16], p[17])  # fmt: skip
    front = (p[18], p[19], p[20], p[21], p[22], p[23], p[24], p[25])
    rear = (p[26], p[27], p[28], p[29], p[30], p[31], p[32], p[33])
    return chassis, (front, rear), (f[0] != 0, f[1] != 0, f[2] != 0, f[3] != 0)
