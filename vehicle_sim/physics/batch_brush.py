"""The brush tyre and its wheel spin on arrays: :mod:`~vehicle_sim.physics.brush` and
:meth:`~vehicle_sim.physics.wheel.Axle.step` of a one-tyre axle, one element per tyre.

Every branch of the reference (off the ground, regularised slip near a standing wheel, full
sliding, a Jacobian the wheel update drops, the force bounded after a large wheel-speed change)
is taken per element, with the reference's float operations in its order (written as the same
expressions, so NumPy rounds each exactly as Python does; ``math.hypot`` through
:func:`~vehicle_sim.physics.batch_hypot.norm`). :func:`axle_step` steps every element on the
common path, adhesion and full sliding alike, without a branch; the few off it (no load, a
regularised slip, a dropped Jacobian, a large wheel-speed change) are found by two reductions
and stepped again by :func:`reference_step`. The slips kappa and alpha are outputs only, so the
batch engine computes them after the stepping (:func:`slips`).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from .batch_hypot import hypot, norm
from .brush import BrushTyre
from .wheel import LINEARISATION_CHECK, Axle

Array = NDArray[np.float64]
Index = NDArray[np.intp] | tuple[NDArray[np.intp], ...]


@dataclass(frozen=True)
class BrushArrays:
    """Per-element parameters of one-tyre brush axles (SI units; one element per tyre, any
    shape: the batch engine's are (2, cases), front then rear)."""

    radius: Array  # r_e [m]
    c_z: Array  # [N/m]
    c_p: Array  # [N/m^2]
    mu: Array  # [-]
    v_eps: Array  # [m/s]
    inertia: Array  # axle spin inertia [kg m^2]
    offset: Array  # rolling resistance offset e [m]
    two_cp: Array  # 2 c_p, 2 r_e, -r_e, -v_eps: the fused kernel's constants
    diameter: Array
    neg_radius: Array
    neg_v_eps: Array

    @classmethod
    def of(cls, axles: list[list[Axle]]) -> BrushArrays:
        """The parameters of ``axles`` (rows of one-tyre :class:`BrushTyre` axles)."""
        tyres = [[axle.tyre for axle in row] for row in axles]
        assert all(isinstance(t, BrushTyre) for row in tyres for t in row)
        params = [[t.params for t in row if isinstance(t, BrushTyre)] for row in tyres]

        def of(values: list[list[float]]) -> Array:
            return np.array(values, dtype=np.float64)

        radius = of([[t.radius for t in row] for row in tyres])
        c_p = of([[p.c_p for p in row] for row in params])
        v_eps = of([[p.v_eps for p in row] for row in params])
        return cls(
            radius,
            of([[p.c_z for p in row] for row in params]),
            c_p,
            of([[p.mu for p in row] for row in params]),
            v_eps,
            of([[axle.inertia for axle in row] for row in axles]),
            of([[axle.rolling_resistance_offset for axle in row] for row in axles]),
            2.0 * c_p,
            2.0 * radius,
            -radius,
            -v_eps,
        )

    def take(self, idx: Index) -> BrushArrays:
        """The elements ``idx``."""
        return BrushArrays(*(getattr(self, f.name)[idx] for f in fields(self)))


class AxleIO(NamedTuple):
    """One step of :func:`axle_step`: its inputs and where its outputs go (arrays of one shape,
    views of the batch engine's rows; ``slip`` has two more leading axes)."""

    slip: Array  # (3, ...): vx - vr (written here), vsy, vx [m/s] (wheel frame)
    fz: Array  # load [N]
    drive: Array  # drive torque [N m]
    brake: Array  # brake torque [N m], >= 0
    omega: Array  # wheel speed [rad/s]
    fx: Array  # out: the step's force [N]
    fy: Array  # out [N]
    mz: Array  # out [N m]
    omega_next: Array  # out: the wheel speed at the next step [rad/s]


def axle_step(p: BrushArrays, io: AxleIO, dt: float, *, resists: bool = True) -> None:
    """:meth:`~vehicle_sim.physics.wheel.Axle.step` per element, into ``io``'s outputs: the
    common path (loaded, rolling, a kept Jacobian, a small wheel-speed change; adhesion or full
    sliding) as the fused kernel (:func:`~vehicle_sim.physics.fused.brush_kernel`) does it,
    every other element again by :func:`reference_step` (call it under
    ``np.errstate(all='ignore')``: the elements off the path may divide by zero).

    Args:
        p: The tyres.
        io: The step's inputs and where its outputs go.
        dt: Step [s].
        resists: False asserts that no element has a brake torque or a rolling resistance
            offset (their resisting torque is 0.0: the wheel runs free)."""
    vx, fz, omega = io.slip[2], io.fz, io.omega
    vr = p.radius * omega
    neg_abs_vr = np.copysign(vr, -1.0)
    np.subtract(vx, vr, out=io.slip[0])
    sigma = io.slip[:2] / neg_abs_vr  # -(vx - vr) / |vr|, -vsy / |vr|: the same floats
    s = norm(sigma)
    mu_fz = p.mu * fz
    a2 = _a2(p, fz)
    g, dg_ds, theta, lam, one_minus = _brush_g(p, a2, mu_fz, s)
    sx, sy = sigma[0], sigma[1]
    mz = -mu_fz * np.sqrt(a2) * theta * sy * one_minus * one_minus
    np.multiply(mz, one_minus, out=io.mz)
    if not _max(lam) < 1.0:  # full sliding somewhere (or a NaN): |F| = mu F_z, no moment
        sliding = lam >= 1.0
        np.copyto(g, mu_fz / s, where=sliding)
        np.copyto(dg_ds, -mu_fz / (s * s), where=sliding)
        np.copyto(io.mz, 0.0, where=sliding)
    inv = -1.0 / (vr * neg_abs_vr)  # (1.0 if vr > 0.0 else -1.0) / (vr * vr)
    d_sigma = io.slip[2:0:-1] * inv  # vx * inv, vsy * inv
    terms = sigma * d_sigma
    ds = (terms[0] + terms[1]) / s
    if not _min(s) > 0.0:  # no slip somewhere (straight ahead at a free-rolling speed)
        np.copyto(ds, 0.0, where=~(s > 0.0))
    dfx = (g * d_sigma[0] + sx * dg_ds * ds) * p.radius
    fx0 = g * sx
    np.multiply(g, sy, out=io.fy)
    checks = np.empty((3, *fz.shape))  # each <= 0 on the common path (NaN: off it)
    jac = np.divide(p.neg_radius * dfx, p.inertia, out=checks[0])
    inertia_den = p.inertia * (1.0 - dt * jac)
    free = omega + dt * (io.drive - fx0 * p.radius) / inertia_den
    if resists:
        hold = dt * (io.brake + fz * p.offset) / inertia_den
        # 0.0 where |free| <= hold (free - free), else free - copysign(hold, free)
        np.subtract(free, np.copysign(np.minimum(hold, np.abs(free)), free), out=io.omega_next)
    else:  # no brake, no rolling resistance: free itself (0.0 for -0.0, as the kernel)
        np.add(free, 0.0, out=io.omega_next)
    change = dfx * (io.omega_next - omega)
    np.add(fx0, change, out=io.fx)
    # Off the common path: mu F_z <= 0, |vr| < v_eps, jac > 0 or not finite,
    # |change| > LINEARISATION_CHECK * fz; each a sign (or a NaN) the reductions see.
    np.subtract(neg_abs_vr, p.neg_v_eps, out=checks[1])
    np.subtract(np.abs(change), LINEARISATION_CHECK * fz, out=checks[2])
    if not (_min(mu_fz) > 0.0 and _max(checks) <= 0.0):
        _off_path(p, io, dt, ~((mu_fz > 0.0) & (checks <= 0.0).all(axis=0)))


def _max(x: Array) -> float:
    """The largest element (NaN if any is NaN), without ``ndarray.max``'s Python wrapper."""
    return float(np.maximum.reduce(x, axis=None))


def _min(x: Array) -> float:
    """The smallest element (NaN if any is NaN)."""
    return float(np.minimum.reduce(x, axis=None))


def _a2(p: BrushArrays, fz: Array) -> Array:
    """The contact half-length squared [m^2]: rho (2 r_e - rho), rho = min(fz / c_z, r_e)."""
    rho = np.minimum(fz / p.c_z, p.radius)
    a2: Array = rho * (p.diameter - rho)
    return a2


def _brush_g(
    p: BrushArrays, a2: Array, mu_fz: Array, s: Array
) -> tuple[Array, Array, Array, Array, Array]:
    """Adhesion's G = |F| / |sigma| and dG/ds, theta, lambda and 1 - lambda (the fused
    kernel's floats)."""
    three_mu_fz = 3.0 * mu_fz
    theta = p.two_cp * a2 / three_mu_fz
    lam = theta * s
    g_theta = three_mu_fz * theta
    one_minus = 1.0 - lam
    g = g_theta * (one_minus + lam * lam / 3.0)  # (1.0 - lam + lam * lam / 3.0)
    dg_ds = g_theta * theta * (2.0 * lam / 3.0 - 1.0)
    return g, dg_ds, theta, lam, one_minus


def _off_path(p: BrushArrays, io: AxleIO, dt: float, rare: NDArray[np.bool_]) -> None:
    """The elements ``rare`` stepped again by :func:`reference_step`, into ``io``'s outputs."""
    idx = np.nonzero(rare)
    sub = (io.slip[2][idx], io.slip[1][idx], io.fz[idx], io.drive[idx], io.brake[idx])
    fx, fy, mz, omega_next = reference_step(p.take(idx), sub, io.omega[idx], dt)
    io.fx[idx], io.fy[idx], io.mz[idx], io.omega_next[idx] = fx, fy, mz, omega_next


def evaluate(
    p: BrushArrays, vx: Array, vsy: Array, fz: Array, omega: Array
) -> tuple[Array, Array, Array, Array]:
    """:meth:`BrushTyre.evaluate` per element: (fx, fy [N], mz [N m], dfx/domega [N s/rad]).

    Args:
        p: The tyres.
        vx: Wheel-frame longitudinal velocity [m/s].
        vsy: Wheel-frame lateral velocity [m/s].
        fz: Load [N].
        omega: Wheel speed [rad/s]."""
    radius, v_eps = p.radius, p.v_eps
    vr = radius * omega
    vsx = vx - vr
    mu_fz = p.mu * fz
    abs_vr = np.abs(vr)
    regularised = abs_vr < v_eps
    vr_n = np.where(regularised, v_eps, abs_vr)
    sx = -vsx / vr_n
    sy = -vsy / vr_n
    s = hypot(sx, sy)
    rho = np.minimum(fz / p.c_z, radius)
    a2 = rho * (2.0 * radius - rho)
    theta = 2.0 * p.c_p * a2 / (3.0 * mu_fz)
    lam = theta * s
    adhesion = lam < 1.0
    one_minus = 1.0 - lam
    g = np.where(adhesion, 3.0 * mu_fz * theta * (1.0 - lam + lam * lam / 3.0), mu_fz / s)
    dg_ds = np.where(
        adhesion, 3.0 * mu_fz * theta * theta * (2.0 * lam / 3.0 - 1.0), -mu_fz / (s * s)
    )
    mz = np.where(
        adhesion, -mu_fz * np.sqrt(a2) * theta * sy * one_minus * one_minus * one_minus, 0.0
    )
    inv = np.where(vr > 0.0, 1.0, -1.0) / (vr * vr)
    dsx = np.where(regularised, 1.0 / v_eps, vx * inv)
    dsy = np.where(regularised, 0.0, vsy * inv)
    ds = np.where(s > 0.0, (sx * dsx + sy * dsy) / s, 0.0)
    dfx = (g * dsx + sx * dg_ds * ds) * radius
    loaded = mu_fz > 0.0
    return (
        np.where(loaded, g * sx, 0.0),
        np.where(loaded, g * sy, 0.0),
        np.where(loaded, mz, 0.0),
        np.where(loaded, dfx, 0.0),
    )


def wheel_step(
    p: BrushArrays, omega: Array, fx: Array, dfx: Array, drive: Array, resist: Array, dt: float
) -> Array:
    """:func:`~vehicle_sim.physics.wheel.wheel_step` per element: omega dt [s] later [rad/s].

    Args:
        p: The tyres (radius, inertia).
        omega: Wheel speed [rad/s].
        fx: Longitudinal force [N].
        dfx: d fx / d omega [N s/rad].
        drive: Drive torque [N m].
        resist: Brake and rolling resistance torque [N m], >= 0.
        dt: Step [s]."""
    radius, inertia = p.radius, p.inertia
    jac = -radius * dfx / inertia
    jac = np.where((jac > 0.0) | ~np.isfinite(jac), 0.0, jac)
    den = 1.0 - dt * jac
    free = omega + dt * (drive - fx * radius) / (inertia * den)
    hold = dt * resist / (inertia * den)
    out: Array = np.where(np.abs(free) <= hold, 0.0, free - np.copysign(hold, free))
    return out


def reference_step(
    p: BrushArrays,
    inputs: tuple[Array, Array, Array, Array, Array],
    omega: Array,
    dt: float,
) -> tuple[Array, Array, Array, Array]:
    """:meth:`~vehicle_sim.physics.wheel.Axle.step` per element, every branch (1-D arrays).

    Args:
        p: The tyres.
        inputs: vx, vsy [m/s] (wheel frame), fz [N], drive, brake torque [N m].
        omega: Wheel speed [rad/s].
        dt: Step [s].

    Returns:
        fx (the step's force), fy [N], mz [N m] and omega at the next step [rad/s]."""
    vx, vsy, fz, drive, brake = inputs
    fx0, fy, mz, dfx = evaluate(p, vx, vsy, fz, omega)
    load = np.where(fz > 0.0, fz, 0.0)
    resist = brake + load * p.offset
    omega_next = wheel_step(p, omega, fx0, dfx, drive, resist, dt)
    change = dfx * (omega_next - omega)
    fx = fx0 + change
    big = np.flatnonzero(np.abs(change) > LINEARISATION_CHECK * load)
    if len(big):
        _bound(p.take(big), (vx[big], vsy[big], fz[big], drive[big], resist[big]), big,
               (omega, fx0, fx, omega_next), dt)  # fmt: skip
    return fx, fy, mz, omega_next


def _bound(
    p: BrushArrays,
    inputs: tuple[Array, Array, Array, Array, Array],
    idx: NDArray[np.intp],
    state: tuple[Array, Array, Array, Array],
    dt: float,
) -> None:
    """The reference's bounded force for the elements ``idx`` of a large wheel-speed change:
    ``fx`` between its start and true end values, the wheel re-advanced with it (in place)."""
    vx, vsy, fz, drive, resist = inputs
    omega_all, fx0_all, fx_all, next_all = state
    omega, fx0, fx = omega_all[idx], fx0_all[idx], fx_all[idx]
    end = evaluate(p, vx, vsy, fz, next_all[idx])[0]
    low = np.where(end < fx0, end, fx0)  # Python's min(fx0, end), max(fx0, end)
    high = np.where(end > fx0, end, fx0)
    bounded = np.where(low > fx, low, fx)
    bounded = np.where(high < bounded, high, bounded)
    redo = bounded != fx
    if redo.any():
        sub = np.flatnonzero(redo)
        zero = np.zeros(len(sub))
        p_sub = p.take(sub)
        fx_all[idx[sub]] = bounded[sub]
        next_all[idx[sub]] = wheel_step(
            p_sub, omega[sub], bounded[sub], zero, drive[sub], resist[sub], dt
        )


def slips(p: BrushArrays, slip: Array, out: Array) -> None:
    """kappa [-] and alpha [rad] as :meth:`BrushTyre.evaluate` reports them, any shape.

    Args:
        p: The tyres (v_eps), broadcast over the leading axes.
        slip: (..., 3, *p's shape): vx - vr, vsy, vx [m/s] (wheel frame), as
            :func:`axle_step` left them.
        out: (..., 2, *p's shape): alpha, then kappa."""
    vsx, vsy, vx = slip[..., 0, :, :], slip[..., 1, :, :], slip[..., 2, :, :]
    np.divide(-vsx, np.maximum(np.abs(vx), p.v_eps), out=out[..., 1, :, :])
    np.arctan2(-vsy, vx, out=out[..., 0, :, :])
