"""The lockstep step of :mod:`~vehicle_sim.physics.step` fused into one loop: the in-process
runner's fast path for open-loop runs.

:func:`run_chunk` steps the whole vehicle as :func:`~vehicle_sim.physics.step.step` does, bit for
bit: the same float operations on the same values in the same order, inlined, with the
parameters read once into locals (a constant that the reference computes the same way every step,
such as ``1.0 - drive_split_front``, is computed once: the same float). No object is kept per
step: each row is packed (:data:`ROW`, one ``Struct.pack_into`` call) straight into the runner's
float64 array, in the order of :data:`~vehicle_sim.physics.step.COLUMNS`, so its floats die at
once and no conversion of Python floats follows (a flat list of the rows' floats, turned into
float64 by ``np.fromiter`` afterwards, cost 38 % of the loop: docs/BENCHMARKS.md).

Each axle is an :data:`AxleKernel`: the brush tyre on a one-tyre axle has an inlined kernel for
its common case (loaded, rolling, adhesion region, small wheel-speed change); every other case,
and every other tyre model or tyre count, calls the reference
:meth:`~vehicle_sim.physics.wheel.Axle.step`, so the kernel is the reference whatever the input.
``test/physics/test_fused.py`` checks both against the reference functions on random states.

The runner keeps the reference for what this loop does not judge: a chunk whose rows are not all
finite, or that raised, is stepped again from its first state by the reference loop, which stops
at the first non-finite row as before.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, NamedTuple

from .brush import BrushTyre
from .chassis import ChassisState, Commands
from .step import COLUMNS, SimState, VehicleModel
from .tyre_types import new_tuple
from .wheel import LINEARISATION_CHECK, Axle, AxleInput

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

#: One axle's step: (vx, vsy [m/s] wheel frame, fz, dfz [N], drive, brake [N m], omega [rad/s])
#: to (fx, fy [N] wheel frame, mz [N m], kappa [-], alpha [rad], omega at the next step [rad/s]),
#: the numbers of :meth:`~vehicle_sim.physics.wheel.Axle.step` (fx the step's force).
AxleKernel = Callable[
    [float, float, float, float, float, float, float],
    tuple[float, float, float, float, float, float],
]

#: A row of :data:`~vehicle_sim.physics.step.COLUMNS` as native float64s, the layout of a row
#: of the runner's C-ordered float64 array (packing copies each float's 8 bytes: NaN and -0.0
#: kept).
ROW = struct.Struct(f'{len(COLUMNS)}d')


class Plan(NamedTuple):
    """A vehicle's constants for :func:`run_chunk`, read once (SI units; dt [s] the step)."""

    dt: float
    linear: bool  # chassis.model == 'linear': forces and velocities not rotated by the steer
    holds_speed: bool
    load_transfer: bool  # longitudinal
    lateral: bool  # lateral load transfer
    mass: float
    izz: float
    a: float
    b: float
    h: float
    track_wheelbase: float  # track * wheelbase [m^2]
    wheelbase: float
    weight_sin: float  # m g sin(grade) [N]
    weight_cos: float  # m g cos(grade) [N]
    g_sin: float  # g sin(grade) [m/s^2]
    static_front: float  # [N]
    drag: float  # 0.5 rho Cd A [kg/m]
    h_air: float
    drive_front: float  # drive_split_front
    drive_rear: float  # 1 - drive_split_front
    brake_front: float
    brake_rear: float
    front: AxleKernel
    rear: AxleKernel


def plan(model: VehicleModel, dt: float) -> Plan:
    """The constants and axle kernels of ``model`` stepped at dt [s]."""
    p = model.chassis
    cos_g, sin_g, weight, static_front = p.statics
    return Plan(
        dt,
        p.model == 'linear',
        p.holds_speed,
        p.longitudinal_load_transfer,
        p.lateral_load_transfer,
        p.mass,
        p.izz,
        p.a,
        p.b,
        p.h,
        p.track * p.wheelbase,
        p.wheelbase,
        weight * sin_g,
        weight * cos_g,
        p.g * sin_g,
        static_front,
        p.drag_coefficient,
        p.h_air,
        p.drive_split_front,
        1.0 - p.drive_split_front,
        p.brake_bias_front,
        1.0 - p.brake_bias_front,
        axle_kernel(model.front, dt),
        axle_kernel(model.rear, dt),
    )


def axle_kernel(axle: Axle, dt: float) -> AxleKernel:
    """The fastest kernel for ``axle`` at dt [s]: inlined brush or the reference step."""
    if type(axle.tyre) is BrushTyre and axle.tyres == 1:
        return brush_kernel(axle, dt)
    return reference_kernel(axle, dt)


def reference_kernel(axle: Axle, dt: float) -> AxleKernel:
    """:meth:`~vehicle_sim.physics.wheel.Axle.step` as an :data:`AxleKernel`."""
    axle_step = axle.step

    def kernel(
        vx: float, vsy: float, fz: float, dfz: float, drive: float, brake: float, omega: float
    ) -> tuple[float, float, float, float, float, float]:
        f, upd = axle_step(new_tuple(AxleInput, (vx, vsy, fz, dfz, drive, brake)), omega, dt)
        return f[0], f[1], f[2], f[3], f[4], upd[0]

    return kernel


def brush_kernel(axle: Axle, dt: float) -> AxleKernel:
    """A one-tyre brush axle (:meth:`BrushTyre.evaluate` and the wheel update inlined) at dt [s];
    the cases off the common path are the reference's."""
    tyre = axle.tyre
    assert isinstance(tyre, BrushTyre)
    bp = tyre.params
    radius, v_eps, c_z, mu = tyre.radius, bp.v_eps, bp.c_z, bp.mu
    two_cp, diameter = 2.0 * bp.c_p, 2.0 * radius
    inertia, offset, neg_radius = axle.inertia, axle.rolling_resistance_offset, -radius
    atan2, hypot, sqrt, copysign = math.atan2, math.hypot, math.sqrt, math.copysign
    ref, inf = reference_kernel(axle, dt), math.inf

    def kernel(
        vx: float, vsy: float, fz: float, dfz: float, drive: float, brake: float, omega: float
    ) -> tuple[float, float, float, float, float, float]:
        vr = radius * omega
        nvsx, nvsy = -(vx - vr), -vsy  # not vr - vx: that is +0.0 where this is -0.0
        abs_vr = abs(vr)
        mu_fz = mu * fz
        if not (mu_fz > 0.0 and abs_vr >= v_eps):  # off the ground, or regularised slip
            return ref(vx, vsy, fz, dfz, drive, brake, omega)
        sx, sy = nvsx / abs_vr, nvsy / abs_vr
        s = hypot(sx, sy)
        rho = radius if radius < (rho := fz / c_z) else rho  # min(fz / c_z, radius)
        a2 = rho * (diameter - rho)
        three_mu_fz = 3.0 * mu_fz
        theta = two_cp * a2 / three_mu_fz
        lam = theta * s
        if not lam < 1.0:  # full sliding
            return ref(vx, vsy, fz, dfz, drive, brake, omega)
        g_theta = three_mu_fz * theta
        g = g_theta * (1.0 - lam + lam * lam / 3.0)
        dg_ds = g_theta * theta * (2.0 * lam / 3.0 - 1.0)
        one_minus = 1.0 - lam
        mz = -mu_fz * sqrt(a2) * theta * sy * one_minus * one_minus * one_minus
        inv = (1.0 if vr > 0.0 else -1.0) / (vr * vr)
        dsx, dsy = vx * inv, vsy * inv
        ds = (sx * dsx + sy * dsy) / s if s > 0.0 else 0.0
        dfx = (g * dsx + sx * dg_ds * ds) * radius
        fx0 = g * sx
        # Axle.step and wheel_step
        jac = neg_radius * dfx / inertia
        if not -inf < jac <= 0.0:  # jac > 0 or not finite: the reference drops it
            return ref(vx, vsy, fz, dfz, drive, brake, omega)
        inertia_den = inertia * (1.0 - dt * jac)
        free = omega + dt * (drive - fx0 * radius) / inertia_den
        resist = brake + fz * offset
        if resist == 0.0:  # hold = +-0: free itself (0.0 for +-0)
            omega_next = free if free else 0.0
        else:
            hold = dt * resist / inertia_den
            omega_next = 0.0 if abs(free) <= hold else free - copysign(hold, free)
        change = dfx * (omega_next - omega)
        if abs(change) > LINEARISATION_CHECK * fz:  # bounded by the end-of-step force
            return ref(vx, vsy, fz, dfz, drive, brake, omega)
        kappa = nvsx / (v_eps if v_eps > (abs_vx := abs(vx)) else abs_vx)  # max(|vx|, v_eps)
        return fx0 + change, g * sy, mz, kappa, atan2(nvsy, vx), omega_next

    return kernel


def run_chunk(
    pl: Plan, state: SimState, commands: Sequence[Commands], steps: range, out: NDArray[np.float64]
) -> SimState:
    """The ``steps`` from ``state``: rows packed into ``out``, the state after the last returned.

    Args:
        pl: The vehicle's constants (:func:`plan`).
        state: The state before the first step (SI units, body frame).
        commands: Every step's commands, by step.
        steps: The steps, consecutive.
        out: The rows (C order), step ``steps[i]``'s in row i, packed as :data:`ROW`."""
    (u, v, r, x, y, yaw, ax, ay), omega_f, omega_r = state
    dt, linear, holds, transfer_on, lateral, m, izz, a, b, h, track_l, wheelbase = pl[:12]
    weight_sin, weight_cos, g_sin, static_front, cd, h_air = pl[12:18]
    front, rear, cos, sin = pl.front, pl.rear, math.cos, math.sin
    pack, size, offset, buf = ROW.pack_into, ROW.size, 0, out.data  # (offset [bytes])
    last: Commands | None = None
    fz1, fz2, dfz1, dfz2 = static_front, weight_cos - static_front, 0.0, 0.0
    for k in steps:
        cmd = commands[k]
        if cmd is not last:  # (a command object repeats over the steps it holds)
            last = cmd
            delta, drive, brake, d_front, d_rear, b_front, b_rear, c, s = _terms(pl, cmd)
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
        fxf, fyf, mzf, kf, af, nf = front(vx1, vsy1, fz1, dfz1, d_front, b_front, omega_f)
        fxr, fyr, mzr, kr, ar, nr = rear(u, v - b * r, fz2, dfz2, d_rear, b_rear, omega_r)
        fx1, fy1 = (fxf, fyf) if linear else (fxf * c - fyf * s, fxf * s + fyf * c)
        ay = (fy1 + fyr) / m
        if holds:
            u_dot, ax = 0.0, -v * r
        else:
            ax = (fx1 + fxr - drag) / m - g_sin
            u_dot = ax + v * r
        v_dot = ay - u * r
        r_dot = (a * fy1 - b * fyr + mzf + mzr) / izz
        pack(
            buf, offset, k * dt, u, v, r, ax, ay, x, y, yaw, af, ar, kf, kr, omega_f, omega_r,
            fxf, fyf, fz1, mzf, fxr, fyr, fz2, mzr, delta, drive, brake, dfz1, dfz2,
        )  # fmt: skip
        offset += size
        cos_y, sin_y = cos(yaw), sin(yaw)
        x += dt * (u * cos_y - v * sin_y)  # (the old u, v, r: they change below)
        y += dt * (u * sin_y + v * cos_y)
        yaw += dt * r
        u, v, r = u + dt * u_dot, v + dt * v_dot, r + dt * r_dot
        omega_f, omega_r = nf, nr
    chassis = new_tuple(ChassisState, (u, v, r, x, y, yaw, ax, ay))
    return new_tuple(SimState, (chassis, omega_f, omega_r))


def _terms(
    pl: Plan, cmd: Commands
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """What a command gives every step it holds: steer [rad], drive, brake [N m], the axles'
    drive and brake torques [N m] (front, rear, front, rear) and cos, sin of the steer (0.0 for
    the linear chassis, which uses neither)."""
    delta, drive, brake = cmd
    linear = pl.linear
    return (
        delta,
        drive,
        brake,
        drive * pl.drive_front,
        drive * pl.drive_rear,
        brake * pl.brake_front,
        brake * pl.brake_rear,
        0.0 if linear else math.cos(delta),
        0.0 if linear else math.sin(delta),
    )
