"""Types shared by every tyre model: the per-step input from the chassis and the force output."""

from __future__ import annotations

from typing import NamedTuple, Protocol

# Builds a NamedTuple from a tuple of its fields, ``new_tuple(TyreForces, (...))``: the
# NamedTuples' generated __new__ costs twice tuple.__new__, and the physics step is a hot path.
new_tuple = tuple.__new__


class TyreForces(NamedTuple):
    """Forces of one tyre (or one axle) in the wheel frame, and its slip state.

    fx, fy [N] longitudinal / lateral force in the wheel frame (x along the wheel heading, y left);
    mz [N m] self-aligning moment about the wheel's z axis (up);
    kappa [-] practical longitudinal slip; alpha [rad] side-slip angle atan2(-Vsy, Vx);
    dfx_domega [N s/rad] partial derivative of fx with respect to the wheel speed omega, which the
    semi-implicit wheel-spin update needs.
    """

    fx: float
    fy: float
    mz: float
    kappa: float
    alpha: float
    dfx_domega: float


class TyreModel(Protocol):
    """What the wheel and chassis code needs from a tyre model.

    ``radius`` [m] is the effective rolling radius r_e; ``evaluate`` takes the wheel-centre
    velocity in the wheel frame (vx forward [m/s], vsy lateral, left positive [m/s]), the normal
    load fz [N] (<= 0 means the wheel is off the ground: zero force) and the wheel speed omega
    [rad/s], and returns the forces. It must return finite numbers for every finite input.
    """

    radius: float

    def evaluate(self, vx: float, vsy: float, fz: float, omega: float) -> TyreForces:
        """Forces at wheel-frame velocity vx, vsy [m/s], load fz [N], wheel speed omega [rad/s].

        Args:
            vx: Wheel-frame longitudinal velocity [m/s].
            vsy: Wheel-frame lateral velocity [m/s].
            fz: Load [N].
            omega: Wheel speed [rad/s].

        Returns:
            Forces [N], aligning moment [N m] and slips."""
        ...
