"""Brush tyre model with combined slip (exercise 4 of the nonlinear bicycle course, document 000).

Theoretical slip (lecture notes p. 140): sigma = -V_s / V_r with the sliding velocity
V_s = (V_x - V_r, V_sy) and the rolling speed V_r = r_e * omega. Parabolic pressure distribution
over a contact patch of half-length a, tread stiffness c_p per unit length [N/m^2]:

    theta = 2 c_p a^2 / (3 mu F_z),  lambda = theta |sigma|
    |F| = 3 mu F_z lambda (1 - lambda + lambda^2 / 3)   for lambda < 1 (adhesion + sliding)
    |F| = mu F_z                                         for lambda >= 1 (full sliding)

with the force along sigma (that is, against the sliding velocity while V_r > 0), so the slope
at zero slip is 2 c_p a^2 and full sliding starts at |sigma| = 3 mu F_z / (2 c_p a^2). The
self-aligning moment is the lateral force times the brush model's pneumatic trail,
Mz = -mu F_z a theta sigma_y (1 - lambda)^3 (zero at full sliding; negative for positive alpha
in ISO axes: it turns the wheel towards its velocity).

The contact half-length follows from the tyre deflection rho = F_z / c_z of a rigid circle of
radius r_f: a = sqrt(r_f^2 - (r_f - rho)^2), clipped at a = r_f. The radius is single-valued
(r_f = r_l = r_e) as the exercise prescribes.

Near a standing wheel the slip is regularised: |V_r| below ``v_eps`` counts as ``v_eps``, which
keeps the force finite and continuous (a locked wheel slides at mu F_z once |V_s| > v_eps/theta)
and keeps the wheel-road contact from becoming an infinitely stiff damper at standstill.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError
from .tyre_types import TyreForces, new_tuple


def _check_positive(owner: str, name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        raise ParameterError(f'{owner}.{name} = {value!r}: must be a finite number > 0')


@dataclass(frozen=True)
class BrushParams:
    """Brush tyre parameters (exercise 3/4 values as defaults)."""

    radius: float = 0.3  # r_f = r_l = r_e [m]
    c_z: float = 250000.0  # vertical stiffness [N/m]
    c_p: float = 9.0e6  # tread element stiffness per unit length [N/m^2]
    mu: float = 1.2  # friction coefficient [-]
    v_eps: float = 0.5  # rolling-speed floor of the slip definition [m/s]

    def __post_init__(self) -> None:
        for name in ('radius', 'c_z', 'c_p', 'mu', 'v_eps'):
            _check_positive('brush', name, getattr(self, name))


class BrushTyre:
    """Brush tyre model; ``evaluate`` follows the :class:`TyreModel` protocol."""

    def __init__(self, params: BrushParams) -> None:
        self.params = params
        self.radius = params.radius
        self._c_z, self._c_p = params.c_z, params.c_p
        self._mu, self._v_eps = params.mu, params.v_eps

    def contact_half_length(self, fz: float) -> float:
        """Half-length a [m] of the contact patch at normal load fz [N]."""
        r = self.radius
        rho = min(fz / self.params.c_z, r)
        return math.sqrt(rho * (2.0 * r - rho))

    def cornering_stiffness(self, fz: float) -> float:
        """Slope dF/dsigma at zero slip, 2 c_p a^2 [N/rad]."""
        a = self.contact_half_length(fz)
        return 2.0 * self.params.c_p * a * a

    def evaluate(self, vx: float, vsy: float, fz: float, omega: float) -> TyreForces:
        """Forces at wheel-frame velocity vx, vsy [m/s], load fz [N], wheel speed omega [rad/s].

        Args:
            vx: Wheel-frame longitudinal velocity [m/s].
            vsy: Wheel-frame lateral velocity [m/s].
            fz: Load [N].
            omega: Wheel speed [rad/s].

        Returns:
            Forces [N], aligning moment [N m] and slips."""
        radius, v_eps = self.radius, self._v_eps
        vr = radius * omega
        vsx = vx - vr
        alpha = math.atan2(-vsy, vx)
        kappa = -vsx / max(abs(vx), v_eps)
        mu_fz = self._mu * fz
        if not mu_fz > 0.0:  # off the ground, or a load so small that mu F_z underflows to 0
            return TyreForces(0.0, 0.0, 0.0, kappa, alpha, 0.0)

        abs_vr = abs(vr)
        regularised = abs_vr < v_eps
        vr_n = v_eps if regularised else abs_vr
        sx = -vsx / vr_n
        sy = -vsy / vr_n
        s = math.hypot(sx, sy)
        rho = min(fz / self._c_z, radius)
        a2 = rho * (2.0 * radius - rho)
        theta = 2.0 * self._c_p * a2 / (3.0 * mu_fz)
        lam = theta * s
        if lam < 1.0:
            # G = |F| / |sigma|; F = G * sigma componentwise.
            g = 3.0 * mu_fz * theta * (1.0 - lam + lam * lam / 3.0)
            dg_ds = 3.0 * mu_fz * theta * theta * (2.0 * lam / 3.0 - 1.0)
            one_minus = 1.0 - lam
            mz = -mu_fz * math.sqrt(a2) * theta * sy * one_minus * one_minus * one_minus
        else:
            g = mu_fz / s
            dg_ds = -mu_fz / (s * s)
            mz = 0.0
        fx = g * sx
        fy = g * sy

        # d(sigma)/d(V_r): sigma_x = -(vx - vr)/|vr|, sigma_y = -vsy/|vr| (for |vr| >= v_eps).
        if regularised:
            dsx, dsy = 1.0 / v_eps, 0.0
        else:
            sign = 1.0 if vr > 0.0 else -1.0
            inv = sign / (vr * vr)
            dsx, dsy = vx * inv, vsy * inv
        ds = (sx * dsx + sy * dsy) / s if s > 0.0 else 0.0
        dfx_dvr = g * dsx + sx * dg_ds * ds
        return new_tuple(TyreForces, (fx, fy, mz, kappa, alpha, dfx_dvr * radius))
