"""Slip kinematics shared by the tyre models that use practical slip (Magic Formula, linear).

Wheel frame ISO 8855 (x along the wheel heading, y left); Vr = omega * radius is the rolling
speed. The inputs are clamped first so that no finite input can overflow a force.
"""

from __future__ import annotations

import math

from vehicle_sim.physics.tyre_types import TyreForces

V_LIMIT = 1.0e6
"""[m/s] Speeds (vx, vsy, omega*radius) are clamped to +-V_LIMIT so no input can overflow."""

FZ_LIMIT = 1.0e9
"""[N] Normal loads are clamped to FZ_LIMIT for the same reason (far above any real tyre)."""


def practical_slip(vx: float, omega_r: float, v_eps: float) -> tuple[float, float]:
    """Longitudinal slip kappa [-] and d(kappa)/d(omega_r) [s/m].

    kappa = (Vr - Vx) / max(|Vr|, |Vx|, v_eps) with Vr = omega * radius: document 002's
    (w R - v) / |w R| in traction, the usual (w R - v) / |v| in braking; v_eps keeps it finite
    at standstill. |kappa| <= 1 when Vr and Vx share a sign, <= 2 otherwise. At the kinks of
    the max() the one-sided derivative of the branch selected below is returned.

    Args:
        vx: Wheel-frame longitudinal velocity [m/s].
        omega_r: Wheel circumferential speed omega R [m/s].
        v_eps: Speed floor of the denominator [m/s].

    Returns:
        (kappa [-], d kappa / d (omega R) [s/m])."""
    den = max(abs(omega_r), abs(vx), v_eps)
    kappa = omega_r / den - vx / den
    if abs(omega_r) >= abs(vx) and abs(omega_r) >= v_eps:
        dkappa = vx * math.copysign(1.0, omega_r) / (omega_r * omega_r)
    else:
        dkappa = 1.0 / den
    return kappa, dkappa


def force_slip_angle(vx: float, vsy: float) -> float:
    """Slip angle [rad] used for the force, atan2(-Vsy, |Vx|), in [-pi/2, pi/2].

    Equals the reported alpha = atan2(-Vsy, Vx) when rolling forward; when reversing it keeps the
    side force opposing the lateral sliding instead of reading alpha near +-pi.
    """
    return math.atan2(-vsy, abs(vx))


def clamp_inputs(
    vx: float, vsy: float, fz: float, omega: float, radius: float
) -> tuple[float, float, float, float]:
    """Clamp vx, vsy, omega*radius to +-V_LIMIT and fz to FZ_LIMIT; returns vx, vsy, fz, Vr.

    Args:
        vx: Wheel-frame longitudinal velocity [m/s].
        vsy: Wheel-frame lateral velocity [m/s].
        fz: Load [N].
        omega: Wheel speed [rad/s].
        radius: Rolling radius [m].

    Returns:
        vx, vsy [m/s], fz [N], Vr [m/s], clamped."""
    omega_max = V_LIMIT / radius
    omega_r = max(-omega_max, min(omega_max, omega)) * radius
    return (
        max(-V_LIMIT, min(V_LIMIT, vx)),
        max(-V_LIMIT, min(V_LIMIT, vsy)),
        min(FZ_LIMIT, fz),
        omega_r,
    )


def slip_state(
    vx: float, vsy: float, fz: float, omega: float, radius: float, v_eps: float
) -> tuple[float, float, float, float, float]:
    """Clamp the inputs and compute both slips from wheel-frame velocity and wheel speed.

    Returns (fz clamped [N], kappa [-], d kappa / d V_r [s/m], alpha reported = atan2(-Vsy, Vx)
    [rad], alpha for the force = atan2(-Vsy, |Vx|) [rad]), shared by the Magic Formula and the
    linear tyre (a plain tuple: both unpack it at once, on the hot path).

    Args:
        vx: Wheel-frame longitudinal velocity [m/s].
        vsy: Wheel-frame lateral velocity [m/s].
        fz: Load [N].
        omega: Wheel speed [rad/s].
        radius: Rolling radius [m].
        v_eps: Speed floor of the slip's denominator [m/s]."""
    vx, vsy, fz, omega_r = clamp_inputs(vx, vsy, fz, omega, radius)
    kappa, dkappa_dvr = practical_slip(vx, omega_r, v_eps)
    return fz, kappa, dkappa_dvr, math.atan2(-vsy, vx), force_slip_angle(vx, vsy)


class SlipTyre:
    """Base of the tyre models on practical slip: :meth:`evaluate` takes the slips of
    :func:`slip_state`, gives zero force for Fz <= 0 and else the model's :meth:`loaded`.

    A model sets ``radius`` [m] (effective rolling radius) and ``v_eps`` [m/s] (speed floor of
    the slip denominator) and defines :meth:`loaded`.
    """

    radius: float
    v_eps: float

    def evaluate(self, vx: float, vsy: float, fz: float, omega: float) -> TyreForces:
        """Forces at wheel-frame velocity vx, vsy [m/s], load fz [N], wheel speed omega [rad/s].

        Args:
            vx: Wheel-frame longitudinal velocity [m/s].
            vsy: Wheel-frame lateral velocity [m/s].
            fz: Load [N].
            omega: Wheel speed [rad/s].

        Returns:
            Forces [N], aligning moment [N m] and slips."""
        fz, kappa, dkappa_dvr, alpha_report, alpha = slip_state(
            vx, vsy, fz, omega, self.radius, self.v_eps
        )
        if not fz > 0.0:
            return TyreForces(0.0, 0.0, 0.0, kappa, alpha_report, 0.0)
        return self.loaded(fz, kappa, dkappa_dvr, alpha_report, alpha)

    def loaded(
        self, fz: float, kappa: float, dkappa_dvr: float, alpha_report: float, alpha: float
    ) -> TyreForces:
        """The forces at a load fz > 0 [N] and the slips as :func:`slip_state` returns them.

        Args:
            fz: Load [N], > 0.
            kappa: Longitudinal slip [-].
            dkappa_dvr: d kappa / d V_r [s/m].
            alpha_report: Slip angle reported [rad].
            alpha: Slip angle of the force [rad].

        Returns:
            Forces [N], aligning moment [N m] and slips.

        Raises:
            NotImplementedError: A subclass must say."""
        raise NotImplementedError
