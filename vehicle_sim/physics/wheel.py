"""Wheel spin of one axle: the semi-implicit update that stays stable at low speed.

    I_p * omega_dot = M_d - M_b * sign(omega) - F_x(omega) * r_e

The tyre makes this stiff: dF_x/domega ~ C_kappa r_e / V_x, so the time constant
tau = I_p V_x / (C_kappa r_e^2) falls below the 1 ms step (explicit Euler diverges for
dt > 2 tau, below about 7 m/s for the exercise car). The update is linearised backward Euler in
the tyre term (exact for a linear tyre, unconditionally stable for any dF_x/domega >= 0) and
implicit in the brake, treated as Coulomb friction: the resisting torque (brake plus rolling
resistance F_z * e) can hold a stopped wheel and slow a spinning one, but never reverses it.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from .tyre_types import TyreForces, TyreModel, new_tuple

# Share of the load above which the linearised force change of one step is checked against
# the exact end-of-step force (below it the tangent error is negligible).
LINEARISATION_CHECK = 0.05


class WheelUpdate(NamedTuple):
    """Result of one wheel-speed step."""

    omega_next: float  # wheel speed at the next step [rad/s]
    omega_dot: float  # mean angular acceleration over the step [rad/s^2]


def wheel_step(
    omega: float,
    fx: float,
    dfx_domega: float,
    drive_torque: float,
    resist_torque: float,
    inertia: float,
    radius: float,
    dt: float,
) -> WheelUpdate:
    """Advance omega [rad/s] by dt [s] under drive and resisting torques [N m] (resist >= 0).

    Args:
        omega: Wheel speed [rad/s].
        fx: Longitudinal tyre force [N].
        dfx_domega: d fx / d omega [N s/rad].
        drive_torque: Drive torque [N m].
        resist_torque: Brake and rolling resistance torque [N m], >= 0.
        inertia: Wheel inertia [kg m^2].
        radius: Rolling radius [m].
        dt: Step [s].

    Returns:
        The wheel speed dt later and its change."""
    jac = -radius * dfx_domega / inertia
    if jac > 0.0 or not math.isfinite(jac):
        jac = 0.0
    den = 1.0 - dt * jac
    free = omega + dt * (drive_torque - fx * radius) / (inertia * den)
    hold = dt * resist_torque / (inertia * den)
    if abs(free) <= hold:
        omega_next = 0.0
    else:
        omega_next = free - math.copysign(hold, free)
    return new_tuple(WheelUpdate, (omega_next, (omega_next - omega) / dt))


class AxleInput(NamedTuple):
    """What the chassis hands one axle each step (wheel frame, SI)."""

    vx: float  # wheel-centre velocity along the wheel heading [m/s]
    vsy: float  # wheel-centre velocity perpendicular to the wheel plane, left positive [m/s]
    fz: float  # total normal load of the axle [N]
    dfz: float  # lateral load transfer: left tyre carries fz/2 + dfz (two-tyre axles) [N]
    drive_torque: float  # drive torque on the axle [N m], positive forward
    brake_torque: float  # brake torque magnitude on the axle [N m], >= 0


class Axle:
    """One axle: a tyre model, one or two tyres with a common spin (solid axle), spin inertia.

    With two tyres both see the axle's slip (single-track kinematics) and loads fz/2 +- dfz.
    """

    def __init__(
        self,
        tyre: TyreModel,
        tyres: int = 1,
        inertia: float = 2.0,
        rolling_resistance_offset: float = 0.0,
    ) -> None:
        self.tyre = tyre
        self.tyres = tyres
        self.inertia = inertia * tyres  # per-wheel inertia I_p [kg m^2] times the wheel count
        self.rolling_resistance_offset = rolling_resistance_offset  # e [m]
        self.radius = tyre.radius
        self._evaluate = tyre.evaluate

    def forces(self, inp: AxleInput, omega: float) -> TyreForces:
        """Total axle forces in the wheel frame at wheel speed omega [rad/s]."""
        if self.tyres == 1:
            return self._evaluate(inp.vx, inp.vsy, inp.fz, omega)
        left = self.tyre.evaluate(inp.vx, inp.vsy, 0.5 * inp.fz + inp.dfz, omega)
        right = self.tyre.evaluate(inp.vx, inp.vsy, 0.5 * inp.fz - inp.dfz, omega)
        return TyreForces(
            left.fx + right.fx,
            left.fy + right.fy,
            left.mz + right.mz,
            left.kappa,
            left.alpha,
            left.dfx_domega + right.dfx_domega,
        )

    def step(self, inp: AxleInput, omega: float, dt: float) -> tuple[TyreForces, WheelUpdate]:
        """Forces over the step from omega, and the wheel speed dt [s] later (a tyre node's step).

        fx is the linearised force at the end of the step, fx(omega) + dfx/domega * d_omega,
        consistent with the backward-Euler wheel update (bounded by the exact end-of-step force
        when the change is large); fy, mz, kappa, alpha are at omega.

        Args:
            inp: The axle's input (wheel-frame velocities, load, torques).
            omega: Wheel speed [rad/s].
            dt: Step [s].

        Returns:
            The forces and the wheel update."""
        _, _, fz, _, drive, brake = inp
        fx0, fy, mz, kappa, alpha, dfx = self.forces(inp, omega)
        load = fz if fz > 0.0 else 0.0
        resist = brake + load * self.rolling_resistance_offset
        inertia, radius = self.inertia, self.radius
        upd = wheel_step(omega, fx0, dfx, drive, resist, inertia, radius, dt)
        # The wheel was advanced with the linearised end-of-step force; hand the chassis the
        # same force so the tyre-road impulse on wheel and body is equal and opposite.
        change = dfx * (upd[0] - omega)
        fx = fx0 + change
        if abs(change) > LINEARISATION_CHECK * load:
            # A large wheel-speed change (launch, lock-up) can carry the tangent past the
            # curve's saturation: keep the force between its start and true end values.
            end = self.forces(inp, upd.omega_next).fx
            bounded = min(max(fx, min(fx0, end)), max(fx0, end))
            if bounded != fx:
                # Re-advance the wheel with the bounded force so both impulses stay equal.
                fx = bounded
                upd = wheel_step(omega, fx, 0.0, drive, resist, inertia, radius, dt)
        return new_tuple(TyreForces, (fx, fy, mz, kappa, alpha, dfx)), upd
