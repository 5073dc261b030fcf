"""The lockstep step of the whole vehicle: the single source of truth for runner and node graph.

One step k (t_k = k dt):
  1. chassis: :func:`~vehicle_sim.physics.chassis.axle_inputs` from the state and commands of k;
  2. each tyre node: :meth:`~vehicle_sim.physics.wheel.Axle.step`: forces at omega_k and
     omega_{k+1};
  3. chassis: :func:`~vehicle_sim.physics.chassis.chassis_step` to the state of k+1.

The nodes call exactly these functions with exactly these floats, so the graph reproduces the
in-process numbers bit for bit. The in-process runner's open-loop runs go through
:mod:`~vehicle_sim.physics.fused`, these same steps inlined into one loop (the same float
operations in the same order; ``test/physics/test_fused.py`` checks it against :func:`step`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import NamedTuple

from .chassis import ChassisParams, ChassisState, Commands, axle_inputs, chassis_step
from .tyre_types import new_tuple
from .wheel import Axle

#: The row of a step, in order: the CSV's columns. Each is carried by one topic field of the
#: graph (vehicle_sim/graph/fields.py names which). No omega_dot: it is (omega_{k+1} - omega_k)
#: / dt of the omega columns, bit for bit.
COLUMNS = (
    't', 'u', 'v', 'r', 'ax', 'ay', 'x', 'y', 'yaw',
    'alpha_front', 'alpha_rear', 'kappa_front', 'kappa_rear', 'omega_front', 'omega_rear',
    'fx_front', 'fy_front', 'fz_front', 'mz_front', 'fx_rear', 'fy_rear', 'fz_rear', 'mz_rear',
    'steering_angle', 'drive_torque', 'brake_torque', 'dfz_front', 'dfz_rear',
)  # fmt: skip
#: Memory a run keeps per step [bytes]: one float64 per column of :data:`COLUMNS`.
BYTES_PER_STEP = 8 * len(COLUMNS)


class VehicleModel(NamedTuple):
    """A built vehicle: chassis parameters and the two axles (tyre model + wheel spin)."""

    chassis: ChassisParams
    front: Axle
    rear: Axle


class SimState(NamedTuple):
    """The simulation's state at one step: chassis and both wheel speeds."""

    chassis: ChassisState
    omega_front: float  # [rad/s]
    omega_rear: float  # [rad/s]


def initial_state(
    vehicle: VehicleModel, u: float, v: float = 0.0, r: float = 0.0, steering_angle: float = 0.0
) -> SimState:
    """State with the given body velocities and wheel speeds for zero longitudinal slip.

    Args:
        vehicle: The vehicle.
        u: Forward speed [m/s], body frame.
        v: Lateral speed [m/s], body frame.
        r: Yaw rate [rad/s].
        steering_angle: Road-wheel steer [rad].

    Returns:
        The state at t = 0, at the odom origin."""
    body = ChassisState(u, v, r)
    front, rear = axle_inputs(body, Commands(steering_angle), vehicle.chassis)
    return SimState(body, front.vx / vehicle.front.radius, rear.vx / vehicle.rear.radius)


def step(
    vehicle: VehicleModel, state: SimState, cmd: Commands, t: float, dt: float
) -> tuple[SimState, tuple[float, ...]]:
    """Advance the whole vehicle one step dt [s]; returns the next state and the row of step k.

    Args:
        vehicle: The vehicle.
        state: State at step k.
        cmd: Commands of step k.
        t: Sim time of step k [s].
        dt: Step [s].

    Returns:
        The state at step k + 1 and step k's row of COLUMNS."""
    c, omega_f, omega_r = state
    p = vehicle.chassis
    fin, rin = axle_inputs(c, cmd, p)
    ff, fu = vehicle.front.step(fin, omega_f, dt)
    rf, ru = vehicle.rear.step(rin, omega_r, dt)
    nxt = chassis_step(c, cmd, ff, rf, p, dt)
    u, v, r, x, y, yaw, _, _ = c
    fxf, fyf, mzf, kappa_f, alpha_f, _ = ff
    fxr, fyr, mzr, kappa_r, alpha_r, _ = rf
    steer, drive, brake = cmd
    # fmt: off
    out = (  # the order of COLUMNS; accelerations are those computed at step k
        t, u, v, r, nxt.ax, nxt.ay, x, y, yaw,
        alpha_f, alpha_r, kappa_f, kappa_r, omega_f, omega_r,
        fxf, fyf, fin.fz, mzf, fxr, fyr, rin.fz, mzr,
        steer, drive, brake, fin.dfz, rin.dfz,
    )
    # fmt: on
    return new_tuple(SimState, (nxt, fu.omega_next, ru.omega_next)), out


def non_finite(named: Iterable[tuple[str, float]]) -> list[tuple[str, float]]:
    """The (name, value) pairs of ``named`` whose value is NaN or infinite, in order."""
    return [(name, value) for name, value in named if not math.isfinite(value)]


def divergence_message(k: int, t: float, bad: list[tuple[str, float]]) -> str:
    """What a runner reports when step k at sim time t [s] produced the non-finite ``bad``.

    Args:
        k: Step index.
        t: Sim time [s].
        bad: (quantity, value) of each non-finite output.

    Returns:
        The message."""
    name, value = bad[0]
    others = ', '.join(n for n, _ in bad[1:])
    return (
        f'the simulation diverged at step {k} (t = {t:.9g} s): {name} = {value!r}, the first '
        f'non-finite quantity' + (f' (also {others})' if others else '')
    )
