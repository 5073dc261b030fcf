"""The lockstep step of the whole vehicle: the single source of truth for runner and node graph.

One step k (t_k = k dt):
  1. chassis: :func:`~vehicle_sim.physics.chassis.axle_inputs` from the state and commands of k;
  2. each tyre node: :meth:`~vehicle_sim.physics.wheel.Axle.step`: forces at omega_k and
     omega_{k+1};
  3. chassis: :func:`~vehicle_sim.physics.chassis.chassis_step` to the state of k+1.
The nodes call exactly these functions with exactly these floats, so the graph reproduces the
in-process numbers bit for bit.
"""

from __future__ import annotations

from typing import NamedTuple

from .chassis import ChassisParams, ChassisState, Commands, axle_inputs, chassis_step
from .tyre_types import TyreForces
from .wheel import Axle, AxleInput

COLUMNS = (
    't', 'u', 'v', 'r', 'ax', 'ay', 'x', 'y', 'yaw',
    'alpha_front', 'alpha_rear', 'kappa_front', 'kappa_rear', 'omega_front', 'omega_rear',
    'fx_front', 'fy_front', 'fz_front', 'mz_front', 'fx_rear', 'fy_rear', 'fz_rear', 'mz_rear',
    'steering_angle', 'drive_torque', 'brake_torque',
    'omega_dot_front', 'omega_dot_rear', 'dfz_front', 'dfz_rear',
)  # fmt: skip


# The NamedTuples' generated __new__ costs twice tuple.__new__; this is the hot path.
_new = tuple.__new__


class VehicleModel(NamedTuple):
    """A built vehicle: chassis parameters and the two axles (tyre model + wheel spin)."""

    chassis: ChassisParams
    front: Axle
    rear: Axle


class SimState(NamedTuple):
    chassis: ChassisState
    omega_front: float  # [rad/s]
    omega_rear: float  # [rad/s]


def initial_state(
    vehicle: VehicleModel, u: float, v: float = 0.0, r: float = 0.0, steering_angle: float = 0.0
) -> SimState:
    """State with the given body velocities and wheel speeds for zero longitudinal slip."""
    body = ChassisState(u, v, r)
    front, rear = axle_inputs(body, Commands(steering_angle), vehicle.chassis)
    return SimState(body, front.vx / vehicle.front.radius, rear.vx / vehicle.rear.radius)


def row(
    t: float,
    state: SimState,
    nxt: ChassisState,
    cmd: Commands,
    fin: AxleInput,
    rin: AxleInput,
    ff: TyreForces,
    rf: TyreForces,
    od_front: float,
    od_rear: float,
) -> tuple[float, ...]:
    """One output row in :data:`COLUMNS` order; accelerations are those computed at step k."""
    c = state.chassis
    return (
        t, c.u, c.v, c.r, nxt.ax, nxt.ay, c.x, c.y, c.yaw,
        ff.alpha, rf.alpha, ff.kappa, rf.kappa, state.omega_front, state.omega_rear,
        ff.fx, ff.fy, fin.fz, ff.mz, rf.fx, rf.fy, rin.fz, rf.mz,
        cmd.steering_angle, cmd.drive_torque, cmd.brake_torque,
        od_front, od_rear, fin.dfz, rin.dfz,
    )  # fmt: skip


def step(
    vehicle: VehicleModel, state: SimState, cmd: Commands, t: float, dt: float
) -> tuple[SimState, tuple[float, ...]]:
    """Advance the whole vehicle one step dt [s]; returns the next state and the row of step k."""
    fin, rin = axle_inputs(state.chassis, cmd, vehicle.chassis)
    ff, fu = vehicle.front.step(fin, state.omega_front, dt)
    rf, ru = vehicle.rear.step(rin, state.omega_rear, dt)
    c = state.chassis
    nxt = chassis_step(c, cmd, ff, rf, vehicle.chassis, dt)
    out = (
        t,
        c.u,
        c.v,
        c.r,
        nxt.ax,
        nxt.ay,
        c.x,
        c.y,
        c.yaw,
        ff.alpha,
        rf.alpha,
        ff.kappa,
        rf.kappa,
        state.omega_front,
        state.omega_rear,
        ff.fx,
        ff.fy,
        fin.fz,
        ff.mz,
        rf.fx,
        rf.fy,
        rin.fz,
        rf.mz,
        cmd.steering_angle,
        cmd.drive_torque,
        cmd.brake_torque,
        fu.omega_dot,
        ru.omega_dot,
        fin.dfz,
        rin.dfz,
    )  # fmt: skip  (the order of COLUMNS; the same as row(), inlined for speed)
    return _new(SimState, (nxt, fu.omega_next, ru.omega_next)), out
