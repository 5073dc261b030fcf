"""What a controller sees and answers: the observation of tick k and the three command channels.

A controller (in-process or a node of the graph) reads ``/vehicle/odometry`` stamped t_k: the
chassis publishes the body state *at* step k (the state before step k is integrated, row k of a
run), with the yaw as the quaternion (0, 0, sin(yaw / 2), cos(yaw / 2)). The functions here are
that arithmetic, once: :func:`odometry_fields` is what the chassis encodes, and
:func:`observation_of_odometry` is what a controller node decodes; the in-process runner goes
through both (:func:`observe`), so a controller computes from the same floats either way and a
closed loop through the graph can equal the in-process one bit for bit.

A :class:`ControlOutput` component of NaN means "this controller does not command that
channel": the scenario's events stay in force there (:mod:`vehicle_sim.control.timing`).
"""

from __future__ import annotations

import math
from typing import NamedTuple, Protocol

from ..physics.chassis import ChassisState

NOT_COMMANDED = math.nan  # a ControlOutput component that leaves the channel to the events
CHANNELS = ('steering_angle', 'drive_torque', 'brake_torque')


class Observation(NamedTuple):
    """The odometry of tick k: pose in ``odom`` [m, rad], body velocities [m/s, rad/s], t [s]."""

    t: float  # stamp t_k [s]
    x: float
    y: float
    yaw: float  # 2 atan2(q_z, q_w), in [-pi, pi]
    u: float  # forward velocity (body x) [m/s]
    v: float  # lateral velocity (body y) [m/s]
    r: float  # yaw rate [rad/s]


class ControlOutput(NamedTuple):
    """A controller's answer; NaN = not commanding that channel."""

    steering_angle: float = NOT_COMMANDED  # front-wheel steer [rad], positive turns left
    drive_torque: float = NOT_COMMANDED  # total drive torque at the wheels [N m]
    brake_torque: float = NOT_COMMANDED  # total brake torque [N m], >= 0


NOTHING = ControlOutput()


class Controller(Protocol):
    """A sampled controller: ``update`` is called once per control tick, in tick order."""

    name: str

    def reset(self) -> None:
        """Forget every state (integrators, path cursor): as before the first tick."""
        ...

    def update(self, obs: Observation) -> ControlOutput:
        """The answer to the tick whose odometry is ``obs``."""
        ...


def stamp_of_step(k: int, dt_ns: int) -> tuple[int, int]:
    """(sec, nanosec) of step k on a clock of dt_ns [ns] steps: exact integer arithmetic, as the
    chassis stamps its messages."""
    return divmod(k * dt_ns, 1_000_000_000)


OdometryFields = tuple[int, int, float, float, float, float, float, float, float]


def odometry_fields(k: int, dt_ns: int, state: ChassisState) -> OdometryFields:
    """The values of ``/vehicle/odometry`` stamped t_k in the chassis' codec order: sec, nanosec,
    x, y [m], q_z, q_w, u, v [m/s], r [rad/s]; ``state`` is the body state at step k.

    Args:
        k: Step index.
        dt_ns: Step [ns].
        state: Body state at step k (odom frame).

    Returns:
        The odometry message's fields."""
    sec, nsec = stamp_of_step(k, dt_ns)
    half = 0.5 * state.yaw
    return (
        sec,
        nsec,
        state.x,
        state.y,
        math.sin(half),
        math.cos(half),
        state.u,
        state.v,
        state.r,
    )


def observation_of_odometry(
    sec: int, nanosec: int, x: float, y: float, qz: float, qw: float, u: float, v: float, r: float
) -> Observation:
    """What a controller takes from an odometry message (yaw from the planar quaternion).

    Args:
        sec: Stamp seconds.
        nanosec: Stamp nanoseconds.
        x: Position x [m], odom frame.
        y: Position y [m], odom frame.
        qz: Orientation quaternion z.
        qw: Orientation quaternion w.
        u: Forward speed [m/s], body frame.
        v: Lateral speed [m/s], body frame.
        r: Yaw rate [rad/s].

    Returns:
        The controller's observation."""
    t = (sec * 1_000_000_000 + nanosec) / 1e9
    yaw = math.remainder(2.0 * math.atan2(qz, qw), 2.0 * math.pi)
    return Observation(t, x, y, yaw, u, v, r)


def observe(k: int, dt_ns: int, state: ChassisState) -> Observation:
    """The observation of tick k, through the odometry message's arithmetic.

    Args:
        k: Tick's step index.
        dt_ns: Step [ns].
        state: Body state at step k.

    Returns:
        The observation the controller node would get."""
    return observation_of_odometry(*odometry_fields(k, dt_ns, state))


def dt_ns_of(dt: float) -> int:
    """The step [ns] of a step dt [s], as the chassis rounds it."""
    return round(dt * 1e9)
