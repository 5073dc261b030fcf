"""The brush tyre and its wheel spin on arrays: :mod:`~vehicle_sim.physics.brush` and
:meth:`~vehicle_sim.physics.wheel.Axle.step` of a one-tyre axle, one element per tyre.

Every branch of the reference (off the ground, regularised slip near a standing wheel, full
sliding, a Jacobian the wheel update drops, the force bounded after a large wheel-speed change)
is taken per element, with the reference's float operations in its order (written as the same
expressions, so NumPy rounds each exactly as Python does; ``math.hypot`` through
:func:`~vehicle_sim.physics.batch_hypot.hypot`). The slips kappa and alpha are outputs only,
so the batch engine computes them after the stepping (:func:`slips`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .batch_hypot import hypot
from .brush import BrushTyre
from .wheel import LINEARISATION_CHECK, Axle

Array = NDArray[np.float64]


@dataclass(frozen=True)
class BrushArrays:
    """Per-element parameters of one-tyre brush axles (SI units; one element per tyre)."""

    radius: Array  # r_e [m]
    c_z: Array  # [N/m]
    c_p: Array  # [N/m^2]
    mu: Array  # [-]
    v_eps: Array  # [m/s]
    inertia: Array  # axle spin inertia [kg m^2]
    offset: Array  # rolling resistance offset e [m]
    two_cp: Array  # 2 c_p, 2 r_e, -r_e: the fused kernel's constants
    diameter: Array
    neg_radius: Array

    @classmethod
    def of(cls, axles: list[Axle]) -> BrushArrays:
        """The parameters of ``axles`` (each a one-tyre :class:`BrushTyre` axle)."""
        tyres = [axle.tyre for axle in axles]
        assert all(isinstance(t, BrushTyre) for t in tyres)
        params = [t.params for t in tyres if isinstance(t, BrushTyre)]
        radius, c_p = np.array([t.radius for t in tyres]), np.array([p.c_p for p in params])
        return cls(
            radius,
            np.array([p.c_z for p in params]),
            c_p,
            np.array([p.mu for p in params]),
            np.array([p.v_eps for p in params]),
            np.array([axle.inertia for axle in axles]),
            np.array([axle.rolling_resistance_offset for axle in axles]),
            2.0 * c_p,
            2.0 * radius,
            -radius,
        )

    def take(self, idx: NDArray[np.intp]) -> BrushArrays:
        """The elements ``idx``."""
        return BrushArrays(*(getattr(self, f)[idx] for f in self.__dataclass_fields__))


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


def axle_step(
    p: BrushArrays,
    inputs: tuple[Array, Array, Array, Array, Array],
    omega: Array,
    dt: float,
) -> tuple[Array, Array, Array, Array]:
    """:meth:`~vehicle_sim.physics.wheel.Axle.step` per element: the common case (loaded,
    rolling, adhesion, a kept Jacobian, a small wheel-speed change) as the fused kernel
    (:func:`~vehicle_sim.physics.fused.brush_kernel`) does it, every other element again by
    :func:`reference_step`.

    Args:
        p: The tyres.
        inputs: vx, vsy [m/s] (wheel frame), fz [N], drive, brake torque [N m].
        omega: Wheel speed [rad/s].
        dt: Step [s].

    Returns:
        fx (the step's force), fy [N], mz [N m] and omega at the next step [rad/s]."""
    vx, vsy, fz, drive, brake = inputs
    radius, inertia = p.radius, p.inertia
    vr = radius * omega
    abs_vr = np.abs(vr)
    mu_fz = p.mu * fz
    sx, sy = -(vx - vr) / abs_vr, -vsy / abs_vr
    s = hypot(sx, sy)
    rho = np.minimum(fz / p.c_z, radius)
    a2 = rho * (p.diameter - rho)
    three_mu_fz = 3.0 * mu_fz
    theta = p.two_cp * a2 / three_mu_fz
    lam = theta * s
    g_theta = three_mu_fz * theta
    g = g_theta * (1.0 - lam + lam * lam / 3.0)
    dg_ds = g_theta * theta * (2.0 * lam / 3.0 - 1.0)
    one_minus = 1.0 - lam
    mz = -mu_fz * np.sqrt(a2) * theta * sy * one_minus * one_minus * one_minus
    inv = np.copysign(1.0, vr) / (vr * vr)  # vr != 0 here: 1.0 if vr > 0.0 else -1.0
    dsx, dsy = vx * inv, vsy * inv
    ds = np.where(s > 0.0, (sx * dsx + sy * dsy) / s, 0.0)
    dfx = (g * dsx + sx * dg_ds * ds) * radius
    fx0 = g * sx
    jac = p.neg_radius * dfx / inertia
    inertia_den = inertia * (1.0 - dt * jac)
    free = omega + dt * (drive - fx0 * radius) / inertia_den
    hold = dt * (brake + fz * p.offset) / inertia_den
    omega_next = np.where(np.abs(free) <= hold, 0.0, free - np.copysign(hold, free))
    change = dfx * (omega_next - omega)
    common = (mu_fz > 0.0) & (abs_vr >= p.v_eps) & (lam < 1.0) & (jac <= 0.0) & (jac > -np.inf)
    common &= np.abs(change) <= LINEARISATION_CHECK * fz
    fx, fy = fx0 + change, g * sy
    if not common.all():
        rare = np.flatnonzero(~common)
        sub = (vx[rare], vsy[rare], fz[rare], drive[rare], brake[rare])
        fx[rare], fy[rare], mz[rare], omega_next[rare] = reference_step(
            p.take(rare), sub, omega[rare], dt
        )
    return fx, fy, mz, omega_next


def reference_step(
    p: BrushArrays,
    inputs: tuple[Array, Array, Array, Array, Array],
    omega: Array,
    dt: float,
) -> tuple[Array, Array, Array, Array]:
    """:meth:`~vehicle_sim.physics.wheel.Axle.step` per element, every branch.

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


def slips(p: BrushArrays, vx: Array, vsy: Array, omega: Array) -> tuple[Array, Array]:
    """kappa [-] and alpha [rad] as :meth:`BrushTyre.evaluate` reports them, any shape.

    Args:
        p: The tyres (radius, v_eps), broadcast over the leading axes.
        vx: Wheel-frame longitudinal velocity [m/s].
        vsy: Wheel-frame lateral velocity [m/s].
        omega: Wheel speed [rad/s]."""
    vsx = vx - p.radius * omega
    kappa: Array = -vsx / np.maximum(np.abs(vx), p.v_eps)
    alpha: Array = np.arctan2(-vsy, vx)
    return kappa, alpha
