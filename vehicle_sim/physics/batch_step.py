"""The lockstep step of :mod:`~vehicle_sim.physics.fused` on arrays: many cases of one step
structure (chassis model and modes, dt) stepped together, one element per case.

The loop body is :func:`~vehicle_sim.physics.fused.run_chunk` written on arrays: the same
expressions in the same order, so each element rounds exactly as the scalar step does. The
tyres of both axles are one array (front cases, then rear cases): one call of
:func:`~vehicle_sim.physics.batch_brush.axle_step` a step. What only the rows need and
nothing feeds back from (t, x, y, yaw, the slips) is computed after a chunk of steps, over the
whole chunk at once (:func:`finish_chunk`); x, y and yaw are running sums in step order, as the
scalar loop adds them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from . import batch_brush
from .batch_brush import BrushArrays
from .step import COLUMNS, VehicleModel

Array = NDArray[np.float64]
COL = {name: i for i, name in enumerate(COLUMNS)}
VX_FRONT, VSY_FRONT = len(COLUMNS), len(COLUMNS) + 1  # extra rows of a chunk: the front tyre's
WIDTH = len(COLUMNS) + 2  # wheel-frame velocities, for its slips


class Structure(NamedTuple):
    """What must be equal for cases to be stepped together: the step's branches and dt [s]."""

    dt: float
    linear: bool
    holds_speed: bool
    load_transfer: bool
    lateral: bool


def structure(model: VehicleModel, dt: float) -> Structure:
    """The :class:`Structure` of ``model`` stepped at dt [s]."""
    p = model.chassis
    linear = p.model == 'linear'
    return Structure(
        dt, linear, p.holds_speed, p.longitudinal_load_transfer, p.lateral_load_transfer
    )


def _column(values: list[float]) -> Array:
    return np.array(values, dtype=np.float64)


@dataclass(frozen=True)
class Vehicles:
    """Per-case constants of the chassis (as :class:`~vehicle_sim.physics.fused.Plan`) and the
    tyres of both axles (front cases, then rear cases)."""

    mass: Array
    izz: Array
    a: Array
    b: Array
    h: Array
    track_wheelbase: Array
    wheelbase: Array
    weight_sin: Array
    weight_cos: Array
    g_sin: Array
    static_front: Array
    drag: Array
    h_air: Array
    drive_front: Array
    drive_rear: Array
    brake_front: Array
    brake_rear: Array
    tyres: BrushArrays = field(repr=False)

    @classmethod
    def of(cls, models: list[VehicleModel]) -> Vehicles:
        """The constants of ``models`` (one-tyre brush axles), one element per model."""
        ps = [m.chassis for m in models]
        statics = [p.statics for p in ps]
        return cls(
            _column([p.mass for p in ps]),
            _column([p.izz for p in ps]),
            _column([p.a for p in ps]),
            _column([p.b for p in ps]),
            _column([p.h for p in ps]),
            _column([p.track * p.wheelbase for p in ps]),
            _column([p.wheelbase for p in ps]),
            _column([w * sin_g for _, sin_g, w, _ in statics]),
            _column([w * cos_g for cos_g, _, w, _ in statics]),
            _column([p.g * sin_g for p, (_, sin_g, _, _) in zip(ps, statics, strict=True)]),
            _column([front for _, _, _, front in statics]),
            _column([p.drag_coefficient for p in ps]),
            _column([p.h_air for p in ps]),
            _column([p.drive_split_front for p in ps]),
            _column([1.0 - p.drive_split_front for p in ps]),
            _column([p.brake_bias_front for p in ps]),
            _column([1.0 - p.brake_bias_front for p in ps]),
            BrushArrays.of([m.front for m in models] + [m.rear for m in models]),
        )


@dataclass
class State:
    """The state of every case before a step: body velocities [m/s, rad/s] (body frame), the
    memorised accelerations [m/s^2], the wheel speeds of both axles (front cases, then rear
    cases) [rad/s], and the running x, y [m], yaw [rad] (odom frame)."""

    u: Array
    v: Array
    r: Array
    ax: Array
    ay: Array
    omega: Array
    x: Array
    y: Array
    yaw: Array


class Commands(NamedTuple):
    """A chunk's commands, shape (steps, cases): steer [rad], its cos and sin (math's), drive
    and brake torque [N m] in total and per axle (front, rear)."""

    delta: Array
    cos: Array
    sin: Array
    drive: Array
    brake: Array
    axle_drive: Array  # (steps, 2 cases): front, then rear
    axle_brake: Array


def step_chunk(veh: Vehicles, kind: Structure, state: State, cmd: Commands, rows: Array) -> None:
    """Steps the chunk of ``cmd`` from ``state`` (updated in place) into ``rows``.

    Args:
        veh: The cases' constants.
        kind: Their step structure.
        state: The state before the chunk's first step; after its last on return.
        cmd: The chunk's commands.
        rows: (steps, WIDTH, cases): each step's row (x, y, yaw, t, the slips: not yet)."""
    dt, linear, holds, transfer, lateral = kind
    n = len(veh.mass)
    m, a, b, h, cd, wheelbase = veh.mass, veh.a, veh.b, veh.h, veh.drag, veh.wheelbase
    u, v, r, ax, ay, omega = state.u, state.v, state.r, state.ax, state.ay, state.omega
    vx, vsy, fz = np.empty(2 * n), np.empty(2 * n), np.empty(2 * n)
    fz[:n] = veh.static_front
    fz[n:] = veh.weight_cos - veh.static_front
    dfz1 = dfz2 = np.zeros(n)
    for j in range(len(cmd.delta)):
        delta, c, s = cmd.delta[j], cmd.cos[j], cmd.sin[j]
        drag = cd * u * np.abs(u)
        if transfer:
            fz[:n] = (
                veh.static_front - (h * (m * ax + veh.weight_sin) + drag * veh.h_air) / wheelbase
            )
            fz[n:] = veh.weight_cos - fz[:n]
        if lateral:
            roll = m * ay * h / veh.track_wheelbase
            dfz1, dfz2 = -roll * b, -roll * a
        vy1 = v + a * r
        if linear:
            vx[:n], vsy[:n] = u, vy1 - u * delta
        else:
            vx[:n], vsy[:n] = u * c + vy1 * s, -u * s + vy1 * c
        vx[n:], vsy[n:] = u, v - b * r
        row = rows[j]
        row[VX_FRONT], row[VSY_FRONT] = vx[:n], vsy[:n]
        inputs = (vx, vsy, fz, cmd.axle_drive[j], cmd.axle_brake[j])
        fx, fy, mz, omega_next = batch_brush.axle_step(veh.tyres, inputs, omega, dt)
        fxf, fyf, fxr, fyr = fx[:n], fy[:n], fx[n:], fy[n:]
        fx1, fy1 = (fxf, fyf) if linear else (fxf * c - fyf * s, fxf * s + fyf * c)
        ay = (fy1 + fyr) / m
        u_dot: Array | float
        if holds:
            u_dot, ax = 0.0, -v * r
        else:
            ax = (fx1 + fxr - drag) / m - veh.g_sin
            u_dot = ax + v * r
        v_dot = ay - u * r
        r_dot = (a * fy1 - b * fyr + mz[:n] + mz[n:]) / veh.izz
        _store(row, (u, v, r, ax, ay, omega, fx, fy, fz, mz, dfz1, dfz2), n)
        u, v, r = u + dt * u_dot, v + dt * v_dot, r + dt * r_dot
        omega = omega_next
    state.u, state.v, state.r, state.ax, state.ay, state.omega = u, v, r, ax, ay, omega


def _store(row: Array, values: tuple[Array, ...], n: int) -> None:
    """A step's state, accelerations and forces into its row (WIDTH, cases)."""
    u, v, r, ax, ay, omega, fx, fy, fz, mz, dfz1, dfz2 = values
    row[COL['u']], row[COL['v']], row[COL['r']] = u, v, r
    row[COL['ax']], row[COL['ay']] = ax, ay
    row[COL['omega_front']], row[COL['omega_rear']] = omega[:n], omega[n:]
    row[COL['fx_front']], row[COL['fy_front']] = fx[:n], fy[:n]
    row[COL['fz_front']], row[COL['mz_front']] = fz[:n], mz[:n]
    row[COL['fx_rear']], row[COL['fy_rear']] = fx[n:], fy[n:]
    row[COL['fz_rear']], row[COL['mz_rear']] = fz[n:], mz[n:]
    row[COL['dfz_front']], row[COL['dfz_rear']] = dfz1, dfz2


def finish_chunk(
    veh: Vehicles, dt: float, state: State, cmd: Commands, first: int, rows: Array
) -> None:
    """The rows' t, x, y, yaw, slips and commands, over the chunk at once.

    Args:
        veh: The cases' constants.
        dt: The step [s].
        state: x, y, yaw before the chunk's first step (advanced past its last on return).
        cmd: The chunk's commands.
        first: The chunk's first step index.
        rows: (steps, WIDTH, cases) as :func:`step_chunk` left them."""
    steps, n = len(cmd.delta), len(veh.mass)
    u, v, r = rows[:, COL['u']], rows[:, COL['v']], rows[:, COL['r']]
    yaw = _running(state.yaw, dt * r)
    cos_y, sin_y = np.cos(yaw[:-1]), np.sin(yaw[:-1])
    x = _running(state.x, dt * (u * cos_y - v * sin_y))
    y = _running(state.y, dt * (u * sin_y + v * cos_y))
    rows[:, COL['yaw']], rows[:, COL['x']], rows[:, COL['y']] = yaw[:-1], x[:-1], y[:-1]
    state.yaw, state.x, state.y = yaw[-1], x[-1], y[-1]
    rows[:, COL['t']] = (np.arange(first, first + steps, dtype=np.float64) * dt)[:, None]
    front, rear = veh.tyres.take(np.arange(n)), veh.tyres.take(np.arange(n, 2 * n))
    omega_f, omega_r = rows[:, COL['omega_front']], rows[:, COL['omega_rear']]
    kf, af = batch_brush.slips(front, rows[:, VX_FRONT], rows[:, VSY_FRONT], omega_f)
    kr, ar = batch_brush.slips(rear, u, v - veh.b * r, omega_r)
    rows[:, COL['kappa_front']], rows[:, COL['alpha_front']] = kf, af
    rows[:, COL['kappa_rear']], rows[:, COL['alpha_rear']] = kr, ar
    rows[:, COL['steering_angle']] = cmd.delta
    rows[:, COL['drive_torque']], rows[:, COL['brake_torque']] = cmd.drive, cmd.brake


def _running(start: Array, increments: Array) -> Array:
    """start, start + inc[0], (start + inc[0]) + inc[1], ...: (steps + 1, cases), summed in
    order as the scalar loop's ``x += ...`` (``np.cumsum`` accumulates sequentially)."""
    out = np.empty((len(increments) + 1, len(start)))
    out[0] = start
    out[1:] = increments
    result: Array = np.cumsum(out, axis=0)
    return result
