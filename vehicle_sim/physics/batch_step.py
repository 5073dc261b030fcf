"""The lockstep step of :mod:`~vehicle_sim.physics.fused` on arrays: many cases of one step
structure (chassis model and modes, dt) stepped together, one element per case.

The loop body is :func:`~vehicle_sim.physics.fused.run_chunk` written on arrays: the same
expressions in the same order, so each element rounds exactly as the scalar step does. A chunk
of steps lives in one preallocated array (:class:`Rows`: step, column, case), reused chunk after
chunk; the step reads its state from its row and writes what it computes straight into its
row's columns (and the next state into the next row), so nothing is copied into the rows. The
tyres of both axles are one (2, cases) array (front, rear): a view of the rows, as the row's
columns for the front and the rear tyre are equally spaced. Terms that are zero for every case
of a group (drag, grade) are left out, which changes no result: ``x + 0.0`` and ``x - 0.0``
are ``x`` except for the sign of a zero, which no sum here keeps. What only the rows need and
nothing feeds back from (t, x, y, yaw, the slips, the lateral load transfer of one-tyre axles,
the commands) is computed after a chunk of steps, over the whole chunk at once
(:func:`finish_chunk`); x, y and yaw are running sums in step order, as the scalar loop adds
them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from . import batch_brush
from .batch_brush import AxleIO, BrushArrays
from .step import COLUMNS, VehicleModel

Array = NDArray[np.float64]
COL = {name: i for i, name in enumerate(COLUMNS)}
SLIP = len(COLUMNS)  # extra columns of the rows: vx - vr, vsy, vx of the front and rear tyre
WIDTH = len(COLUMNS) + 6


def _span(*names: str, stride: int = 1) -> slice:
    """The columns ``names`` as one slice (they must be equally spaced in :data:`COLUMNS`)."""
    first = COL[names[0]]
    assert [COL[name] for name in names] == list(range(first, first + stride * len(names), stride))
    return slice(first, first + stride * (len(names) - 1) + 1, stride)


BODY = _span('u', 'v', 'r')
OMEGA = _span('omega_front', 'omega_rear')
FX, FY = _span('fx_front', 'fx_rear', stride=4), _span('fy_front', 'fy_rear', stride=4)
FZ, MZ = _span('fz_front', 'fz_rear', stride=4), _span('mz_front', 'mz_rear', stride=4)
FRONT = _span('fx_front', 'fy_front')
SLIPS = _span('alpha_front', 'alpha_rear', 'kappa_front', 'kappa_rear')
COMMANDS = _span('steering_angle', 'drive_torque', 'brake_torque')
DFZ = _span('dfz_front', 'dfz_rear')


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
    tyres of both axles ((2, cases): front, rear)."""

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
    drive_split: Array  # (2, cases): drive_split_front, 1 - drive_split_front
    brake_split: Array  # (2, cases): brake_bias_front, 1 - brake_bias_front
    tyres: BrushArrays = field(repr=False)
    ab: Array = field(init=False, repr=False)  # (2, cases): a, b
    has_drag: bool = field(init=False)  # any case with drag, a grade, a rolling resistance
    has_grade: bool = field(init=False)
    has_offset: bool = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'ab', np.stack((self.a, self.b)))
        object.__setattr__(self, 'has_drag', bool(np.any(self.drag != 0.0)))
        grade = np.any(self.weight_sin != 0.0) or np.any(self.g_sin != 0.0)
        object.__setattr__(self, 'has_grade', bool(grade))
        object.__setattr__(self, 'has_offset', bool(np.any(self.tyres.offset != 0.0)))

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
            np.array([[p.drive_split_front for p in ps], [1.0 - p.drive_split_front for p in ps]]),
            np.array([[p.brake_bias_front for p in ps], [1.0 - p.brake_bias_front for p in ps]]),
            BrushArrays.of([[m.front for m in models], [m.rear for m in models]]),
        )


class Rows:
    """A chunk's rows, (steps + 1, WIDTH, cases): step j's state (u, v, r, the wheel speeds) in
    row j and everything its step computes; row ``steps`` holds the state after the chunk.
    The attributes are views of :attr:`data` by step (the tyre columns as (2, cases))."""

    def __init__(self, steps: int, cases: int) -> None:
        self.data: Array = np.zeros((steps + 1, WIDTH, cases))
        data = self.data
        self.body: Array = data[:, BODY]
        self.omega: Array = data[:, OMEGA]
        self.ax: Array = data[:, COL['ax']]
        self.ay: Array = data[:, COL['ay']]
        self.fx: Array = data[:, FX]
        self.fy: Array = data[:, FY]
        self.fz: Array = data[:, FZ]
        self.mz: Array = data[:, MZ]
        self.front: Array = data[:, FRONT]  # fx, fy of the front tyre (wheel frame)
        self.slip: Array = data[:, SLIP:].reshape(steps + 1, 3, 2, cases)

    def carry(self, steps: int, carry: Carry) -> None:
        """The state after ``steps`` steps (row ``steps``) as the next chunk's first row, the
        last step's accelerations into ``carry``."""
        self.body[0], self.omega[0] = self.body[steps], self.omega[steps]
        carry.ax, carry.ay = self.ax[steps - 1].copy(), self.ay[steps - 1].copy()


@dataclass
class Carry:
    """What a chunk takes from the one before: the memorised accelerations [m/s^2] and the
    running x, y [m], yaw [rad] (odom frame), one element per case."""

    ax: Array
    ay: Array
    x: Array
    y: Array
    yaw: Array


class Commands(NamedTuple):
    """A chunk's commands, shape (steps, cases): steer [rad], its cos and sin (math's), drive
    and brake torque [N m]; per axle (steps, 2, cases: front, rear)."""

    delta: Array
    cos: Array
    sin: Array
    drive: Array
    brake: Array
    axle_drive: Array
    axle_brake: Array


def step_chunk(veh: Vehicles, kind: Structure, rows: Rows, cmd: Commands, carry: Carry) -> None:
    """Steps the chunk of ``cmd`` from the state in ``rows``' first row (the accelerations in
    ``carry``) into its rows (x, y, yaw, t, the slips, dfz, the commands: not yet).

    Args:
        veh: The cases' constants.
        kind: Their step structure.
        rows: The chunk's rows.
        cmd: The chunk's commands.
        carry: The accelerations before the chunk."""
    dt, linear = kind.dt, kind.linear
    uv, derivs = np.empty((2, len(veh.mass))), np.zeros((3, len(veh.mass)))
    ax = carry.ax
    resists = veh.has_offset or bool(np.any(cmd.brake != 0.0))
    for j in range(len(cmd.delta)):
        body, slip, fz = rows.body[j], rows.slip[j], rows.fz[j]
        u, v, r = body
        drag = veh.drag * u * np.abs(u) if veh.has_drag else None
        if kind.load_transfer:
            _loads(veh, ax, drag, fz)
        ab_r = veh.ab * r  # a r, b r
        np.subtract(v, ab_r[1], out=slip[1, 1])  # the rear tyre: vx = u, vsy = v - b r
        np.copyto(slip[2, 1], u)
        if linear:
            np.copyto(slip[2, 0], u)
            np.subtract(v + ab_r[0], u * cmd.delta[j], out=slip[1, 0])
        else:
            uv[0] = u
            np.add(v, ab_r[0], out=uv[1])  # u, vy1 = v + a r
            _rotate(uv, cmd.cos[j], cmd.sin[j], slip[2, 0], slip[1, 0])
        io = AxleIO(slip, fz, cmd.axle_drive[j], cmd.axle_brake[j], rows.omega[j],
                    rows.fx[j], rows.fy[j], rows.mz[j], rows.omega[j + 1])  # fmt: skip
        batch_brush.axle_step(veh.tyres, io, dt, resists=resists)
        ax = _accelerations(veh, kind, rows, j, cmd, drag, derivs)
        np.add(body, dt * derivs, out=rows.body[j + 1])


def _rotate(uv: Array, c: Array, s: Array, along: Array, across: Array) -> None:
    """The front wheel frame's velocities: u c + vy1 s and -u s + vy1 c (= vy1 c - u s)."""
    pc, ps = uv * c, uv * s
    np.add(pc[0], ps[1], out=along)
    np.subtract(pc[1], ps[0], out=across)


def _loads(veh: Vehicles, ax: Array, drag: Array | None, fz: Array) -> None:
    """The axle loads with longitudinal load transfer from the memorised ax [N], into fz."""
    t = veh.mass * ax
    if veh.has_grade:
        t = t + veh.weight_sin
    t = veh.h * t
    if drag is not None:
        t = t + drag * veh.h_air
    np.subtract(veh.static_front, t / veh.wheelbase, out=fz[0])
    np.subtract(veh.weight_cos, fz[0], out=fz[1])


def _accelerations(
    veh: Vehicles,
    kind: Structure,
    rows: Rows,
    j: int,
    cmd: Commands,
    drag: Array | None,
    derivs: Array,
) -> Array:
    """Step j's body-frame forces to ax, ay (into its row) and u_dot, v_dot, r_dot (into
    ``derivs``); returns ax."""
    u, v, r = rows.body[j]
    fx, fy, mz = rows.fx[j], rows.fy[j], rows.mz[j]
    if kind.linear:
        fx1, fy1 = fx[0], fy[0]
    else:
        front = rows.front[j]
        pc, ps = front * cmd.cos[j], front * cmd.sin[j]
        fx1, fy1 = pc[0] - ps[1], ps[0] + pc[1]  # fxf c - fyf s, fxf s + fyf c
    m, ay = veh.mass, rows.ay[j]
    ax: Array = rows.ax[j]
    np.divide(fy1 + fy[1], m, out=ay)
    if kind.holds_speed:
        np.negative(v * r, out=ax)  # u_dot stays 0.0
    else:
        t = fx1 + fx[1]
        if drag is not None:
            t = t - drag
        if veh.has_grade:
            np.subtract(t / m, veh.g_sin, out=ax)
        else:
            np.divide(t, m, out=ax)
        np.add(ax, v * r, out=derivs[0])
    np.subtract(ay, u * r, out=derivs[1])
    t = veh.a * fy1 - veh.b * fy[1] + mz[0] + mz[1]
    np.divide(t, veh.izz, out=derivs[2])
    return ax


def finish_chunk(
    veh: Vehicles, kind: Structure, carry: Carry, cmd: Commands, first: int, rows: Rows
) -> None:
    """The rows' t, x, y, yaw, slips, dfz and commands, over the chunk at once.

    Args:
        veh: The cases' constants.
        kind: Their step structure.
        carry: x, y, yaw and ay before the chunk's first step (x, y, yaw advanced past its
            last on return; ax, ay are the caller's to advance).
        cmd: The chunk's commands.
        first: The chunk's first step index.
        rows: The rows as :func:`step_chunk` left them."""
    dt, steps = kind.dt, len(cmd.delta)
    data = rows.data[:steps]
    u, v, r = data[:, COL['u']], data[:, COL['v']], data[:, COL['r']]
    yaw = _running(carry.yaw, dt * r)
    cos_y, sin_y = np.cos(yaw[:-1]), np.sin(yaw[:-1])
    x = _running(carry.x, dt * (u * cos_y - v * sin_y))
    y = _running(carry.y, dt * (u * sin_y + v * cos_y))
    data[:, COL['yaw']], data[:, COL['x']], data[:, COL['y']] = yaw[:-1], x[:-1], y[:-1]
    carry.yaw, carry.x, carry.y = yaw[-1], x[-1], y[-1]
    data[:, COL['t']] = (np.arange(first, first + steps, dtype=np.float64) * dt)[:, None]
    slips = data[:, SLIPS].reshape(steps, 2, 2, -1)
    batch_brush.slips(veh.tyres, rows.slip[:steps], slips)
    commands = data[:, COMMANDS]
    commands[:, 0], commands[:, 1], commands[:, 2] = cmd.delta, cmd.drive, cmd.brake
    if kind.lateral:  # roll = m ay h / (track l) from the memorised ay; dfz = -roll b, -roll a
        ay = np.concatenate((carry.ay[None], data[: steps - 1, COL['ay']]))
        roll = veh.mass * ay * veh.h / veh.track_wheelbase
        data[:, DFZ] = -roll[:, None] * veh.ab[::-1]


def _running(start: Array, increments: Array) -> Array:
    """start, start + inc[0], (start + inc[0]) + inc[1], ...: (steps + 1, cases), summed in
    order as the scalar loop's ``x += ...`` (``np.cumsum`` accumulates sequentially)."""
    out = np.empty((len(increments) + 1, len(start)))
    out[0] = start
    out[1:] = increments
    result: Array = np.cumsum(out, axis=0)
    return result
