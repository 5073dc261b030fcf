"""Linear tyre: forces proportional to slip, optionally saturated at mu * Fz.

fy = C_alpha * alpha, fx = C_kappa * kappa, with kappa the same practical slip as the Magic
Formula tyre (:func:`~vehicle_sim.physics.slip.practical_slip`) and alpha the force
slip angle atan2(-Vsy, |Vx|). Axes: ISO 8855 wheel frame (x along the wheel heading, y left).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vehicle_sim.physics.checks import check_range
from vehicle_sim.physics.slip import SlipTyre
from vehicle_sim.physics.tyre_types import TyreForces


@dataclass(frozen=True)
class LinearTyreParams:
    """Parameters of :class:`LinearTyre`.

    c_alpha [N/rad] cornering stiffness, in (0, 1e7]; c_kappa [N] longitudinal slip stiffness,
    in (0, 1e7]; radius [m] effective rolling radius, in (0, 5]; mu [-] friction coefficient for
    saturation (resultant force clipped to mu*Fz, direction kept), in (0, 3], or 0 for no
    saturation; trail [m] pneumatic trail, mz = -trail * fy, in [0, 1]; v_eps [m/s] speed floor
    of the slip denominator, in (0, 10].
    """

    c_alpha: float = 100000.0
    c_kappa: float = 200000.0
    radius: float = 0.3
    mu: float = 0.0
    trail: float = 0.0
    v_eps: float = 0.1

    def __post_init__(self) -> None:
        owner = 'LinearTyreParams'
        check_range(owner, 'c_alpha', self.c_alpha, 0.0, 1.0e7, low_open=True)
        check_range(owner, 'c_kappa', self.c_kappa, 0.0, 1.0e7, low_open=True)
        check_range(owner, 'radius', self.radius, 0.0, 5.0, low_open=True)
        if self.mu != 0.0:
            check_range(owner, 'mu', self.mu, 0.0, 3.0, low_open=True)
        check_range(owner, 'trail', self.trail, 0.0, 1.0)
        check_range(owner, 'v_eps', self.v_eps, 0.0, 10.0, low_open=True)


class LinearTyre(SlipTyre):
    """Linear tyre (:class:`~vehicle_sim.physics.tyre_types.TyreModel`).

    Fz <= 0 gives zero force. With ``mu`` set, a resultant force above mu*Fz is scaled down to
    mu*Fz keeping its direction, and dfx_domega [N s/rad] is the derivative of the scaled force.
    """

    def __init__(self, params: LinearTyreParams) -> None:
        self.params = params
        self.radius = params.radius
        self.v_eps = params.v_eps

    def loaded(
        self, fz: float, kappa: float, dkappa_dvr: float, alpha_report: float, alpha: float
    ) -> TyreForces:
        """Linear forces at load fz > 0 [N], saturated if ``mu`` is set (slips: slip_state).

        Args:
            fz: Load [N], > 0.
            kappa: Longitudinal slip [-].
            dkappa_dvr: d kappa / d V_r [s/m].
            alpha_report: Slip angle reported [rad].
            alpha: Slip angle of the force [rad].

        Returns:
            Forces [N], aligning moment [N m] and slips."""
        p = self.params
        fx = p.c_kappa * kappa
        fy = p.c_alpha * alpha
        dfx_domega = p.c_kappa * dkappa_dvr * self.radius
        if p.mu > 0.0:
            limit = p.mu * fz
            total = math.hypot(fx, fy)
            if total > limit:
                # d(limit * fx/|F|)/d fx = limit * fy^2 / |F|^3
                dfx_domega *= limit * (fy / total) ** 2 / total
                fx *= limit / total
                fy *= limit / total
        return TyreForces(fx, fy, -p.trail * fy, kappa, alpha_report, dfx_domega)
