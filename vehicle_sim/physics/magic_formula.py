"""Simplified Magic Formula tyre (Chalmers MMF062 form, seed document 002) with combined slip.

Pure longitudinal curve, normalised by the normal load (document 002, Task 1A)::

    Fx/Fz = D sin(C atan(B s - E (B s - atan(B s)))),   B = 100 atan(K) / (C D),  K = 3 pi/180

with the slip s a fraction (0 < s < 1, *not* percent). The extracted text of document 002 has a
misplaced bracket (``sin(C atan(B s) - E (B s) - atan(B s))``); that literal reading peaks at
s = 0.10 on dry asphalt and misses the document's measured table by an RMS of 1.0, whereas the
standard form above peaks at s = 0.280 on dry asphalt (the document quotes an optimum slip of
0.281) and fits the table to an RMS of 0.008, so the standard form is implemented.

Slope at zero slip: d(Fx/Fz)/ds = B C D = 100 atan(K) = 5.231 per unit slip (0.0523 per percent
of slip, i.e. a 3 degree line when the slip axis is in percent), independent of the surface.
This matches the measured table (0.25 at s = 0.05).

Axes: ISO 8855 wheel frame (x along the wheel heading, y left, z up), SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import overload

import numpy as np
import numpy.typing as npt

from vehicle_sim.errors import ParameterError
from vehicle_sim.physics.checks import check_range
from vehicle_sim.physics.slip import SlipTyre
from vehicle_sim.physics.tyre_types import TyreForces

K_DEFAULT = 3.0 * math.pi / 180.0
"""Document 002's K [rad]: B C D = 100 atan(K) is the zero-slip slope of Fx/Fz per unit slip."""

_S_SMALL = 1.0e-9


def mf_stiffness_factor(d: float, c: float, k: float = K_DEFAULT) -> float:
    """Document 002's B = 100 atan(K) / (C D) [-] (per unit slip).

    Args:
        d: Peak factor D [-].
        c: Shape factor C [-].
        k: Document 002's K [-].

    Returns:
        B [-]."""
    return 100.0 * math.atan(k) / (c * d)


@overload
def mf_curve(s: float, d: float, c: float, e: float, b: float) -> float: ...
@overload
def mf_curve(
    s: npt.ArrayLike, d: float, c: float, e: float, b: float
) -> npt.NDArray[np.float64] | float: ...
def mf_curve(
    s: npt.ArrayLike, d: float, c: float, e: float, b: float
) -> npt.NDArray[np.float64] | float:
    """Magic Formula y = D sin(C atan(B s - E (B s - atan(B s)))) for slip ``s`` (odd in s).

    Args:
        s: Slip [-].
        d: Peak factor D.
        c: Shape factor C [-].
        e: Curvature factor E [-].
        b: Stiffness factor B [-].

    Returns:
        y, in D's unit."""
    x = b * np.asarray(s, dtype=float)
    y = d * np.sin(c * np.arctan(x - e * (x - np.arctan(x))))
    return float(y) if y.ndim == 0 else y


def mf_curve_slope(s: float, d: float, c: float, e: float, b: float) -> float:
    """Analytic derivative dy/ds of :func:`mf_curve` (even in s); equals B C D at s = 0.

    Args:
        s: Slip [-].
        d: Peak factor D.
        c: Shape factor C [-].
        e: Curvature factor E [-].
        b: Stiffness factor B [-].

    Returns:
        dy/ds, in D's unit."""
    x = b * s
    phi = x - e * (x - math.atan(x))
    dphi_ds = b * (1.0 - e + e / (1.0 + x * x))
    return d * math.cos(c * math.atan(phi)) * c / (1.0 + phi * phi) * dphi_ds


def normalised_fx(
    s: npt.ArrayLike, d: float, c: float, e: float, k: float = K_DEFAULT
) -> npt.NDArray[np.float64] | float:
    """Fx/Fz [-] of document 002 at longitudinal slip ``s`` [-], with B derived from D and C.

    Args:
        s: Longitudinal slip [-].
        d: Peak factor D [-].
        c: Shape factor C [-].
        e: Curvature factor E [-].
        k: Document 002's K [-].

    Returns:
        Fx/Fz [-]."""
    return mf_curve(s, d, c, e, mf_stiffness_factor(d, c, k))


@dataclass(frozen=True)
class MagicFormulaSurface:
    """Longitudinal Magic Formula coefficients of one road surface (document 002's table).

    d [-] peak friction Fx/Fz, in (0, 3]; c [-] shape factor, in (0, 2]; e [-] curvature, in
    [-20, 1] (E > 1 makes the curve non-monotonic before its peak).
    """

    name: str
    d: float
    c: float
    e: float

    def __post_init__(self) -> None:
        owner = f'MagicFormulaSurface({self.name!r})'
        check_range(owner, 'd', self.d, 0.0, 3.0, low_open=True)
        check_range(owner, 'c', self.c, 0.0, 2.0, low_open=True)
        check_range(owner, 'e', self.e, -20.0, 1.0)


SURFACES: dict[str, MagicFormulaSurface] = {
    'dry_asphalt': MagicFormulaSurface('dry_asphalt', d=1.0, c=1.45, e=-4.0),
    'wet_asphalt': MagicFormulaSurface('wet_asphalt', d=0.6, c=1.35, e=-0.20),
    'ice': MagicFormulaSurface('ice', d=0.10, c=1.50, e=0.80),
}
"""Document 002, Task 1A table (D, C, E) per surface."""


@dataclass(frozen=True)
class MagicFormulaParams:
    """Parameters of :class:`MagicFormulaTyre`.

    radius [m] effective rolling radius, in (0, 5];
    surface: longitudinal D, C, E (:data:`SURFACES`); B follows from k [rad] (document 002's K,
    in (0, 1]) as B = 100 atan(K) / (C D);
    Lateral curve (document 002 gives none; chosen here): D_y = D (one friction coefficient per
    surface, so the pure-slip peaks agree and the combined force stays inside D*Fz);
    c_y [-] = 1.3, Pacejka's usual lateral shape factor, in (0, 2];
    cornering_stiffness_per_load [1/rad] = C_alpha/Fz, in (0, 100]; default 15/rad, mid-range
    for passenger-car tyres (10-20/rad); B_y = cornering_stiffness_per_load / (C_y D_y), so the
    lateral slope at zero, like the longitudinal one, does not depend on the surface;
    e_y [-] = -1.0, in [-20, 1], puts the dry-asphalt lateral peak at about 9 deg;
    v_eps [m/s] speed floor of the slip denominator, in (0, 10];
    trail [m] pneumatic trail for mz = -trail * fy, in [0, 1];
    fz_nominal [N] and load_sensitivity [-]: degressive load dependence, both force curves
    scaled by 1 - load_sensitivity * (Fz - fz_nominal) / fz_nominal (floored at 0.1), as
    Pacejka's p_Dy2 term; fz_nominal = 0 (default) turns it off. Without it a pair of tyres
    at Fz/2 +- dFz sums to the single-tyre force and lateral load transfer has no effect.
    """

    radius: float = 0.3
    surface: MagicFormulaSurface = field(default_factory=lambda: SURFACES['dry_asphalt'])
    k: float = K_DEFAULT
    c_y: float = 1.3
    cornering_stiffness_per_load: float = 15.0
    e_y: float = -1.0
    v_eps: float = 0.1
    trail: float = 0.0
    fz_nominal: float = 0.0
    load_sensitivity: float = 0.0

    def __post_init__(self) -> None:
        owner = 'MagicFormulaParams'
        check_range(owner, 'fz_nominal', self.fz_nominal, 0.0, 1e6)
        check_range(owner, 'load_sensitivity', self.load_sensitivity, 0.0, 1.0)
        if not isinstance(self.surface, MagicFormulaSurface):
            raise ParameterError(
                f'{owner}.surface = {self.surface!r} is not a MagicFormulaSurface; '
                f'use one of SURFACES ({", ".join(SURFACES)})'
            )
        check_range(owner, 'radius', self.radius, 0.0, 5.0, low_open=True)
        check_range(owner, 'k', self.k, 0.0, 1.0, low_open=True)
        check_range(owner, 'c_y', self.c_y, 0.0, 2.0, low_open=True)
        check_range(
            owner,
            'cornering_stiffness_per_load',
            self.cornering_stiffness_per_load,
            0.0,
            100.0,
            low_open=True,
        )
        check_range(owner, 'e_y', self.e_y, -20.0, 1.0)
        check_range(owner, 'v_eps', self.v_eps, 0.0, 10.0, low_open=True)
        check_range(owner, 'trail', self.trail, 0.0, 1.0)


class MagicFormulaTyre(SlipTyre):
    """Magic Formula tyre (:class:`~vehicle_sim.physics.tyre_types.TyreModel`).

    Combined slip (similarity rule on the resultant slip): with kappa [-] and alpha [rad]
    (alpha from :func:`~vehicle_sim.physics.slip.force_slip_angle`), the resultant slip is
    s = sqrt(kappa^2 + alpha^2); both pure curves are evaluated at s and the force is split
    along the slip direction::

        fx = Fz * fx0(s) * kappa / s,   fy = Fz * fy0(s) * alpha / s

    Pure slip reduces to the pure curves; |F| <= max(fx0, fy0) * Fz <= D Fz (friction limited);
    s -> 0 uses the limit fx0(s)/s -> B C D, so the result is finite everywhere.
    The lateral curve takes alpha in rad as its slip. mz = -trail * fy. dfx_domega [N s/rad] is
    the analytic partial derivative with its true sign: positive on the rising part of the
    curve, negative past its peak (wheel.wheel_step drops the destabilising negative part).
    """

    def __init__(self, params: MagicFormulaParams | None = None) -> None:
        self.params = params if params is not None else MagicFormulaParams()
        self.radius = self.params.radius
        self.v_eps = self.params.v_eps
        srf = self.params.surface
        self._bx = mf_stiffness_factor(srf.d, srf.c, self.params.k)
        self._by = self.params.cornering_stiffness_per_load / (self.params.c_y * srf.d)

    def _x_curve(self, s: float) -> tuple[float, float]:
        """fx0(s)/s and dfx0/ds of the pure longitudinal curve at s >= 0."""
        srf = self.params.surface
        slope = mf_curve_slope(s, srf.d, srf.c, srf.e, self._bx)
        if s < _S_SMALL:
            return srf.d * srf.c * self._bx, slope
        return mf_curve(s, srf.d, srf.c, srf.e, self._bx) / s, slope

    def _y_ratio(self, s: float) -> float:
        """fy0(s)/s of the pure lateral curve at s >= 0."""
        p = self.params
        d = p.surface.d
        if s < _S_SMALL:
            return d * p.c_y * self._by
        return mf_curve(s, d, p.c_y, p.e_y, self._by) / s

    def loaded(
        self, fz: float, kappa: float, dkappa_dvr: float, alpha_report: float, alpha: float
    ) -> TyreForces:
        """Combined-slip Magic Formula forces at load fz > 0 [N] (slips: slip_state).

        Args:
            fz: Load [N], > 0.
            kappa: Longitudinal slip [-].
            dkappa_dvr: d kappa / d V_r [s/m].
            alpha_report: Slip angle reported [rad].
            alpha: Slip angle of the force [rad].

        Returns:
            Forces [N], aligning moment [N m] and slips."""
        p = self.params
        s = math.hypot(kappa, alpha)
        gx, dfx0 = self._x_curve(s)
        gy = self._y_ratio(s)
        if p.fz_nominal > 0.0:
            fz_eff = fz * max(1.0 - p.load_sensitivity * (fz - p.fz_nominal) / p.fz_nominal, 0.1)
        else:
            fz_eff = fz
        fx = fz_eff * gx * kappa
        fy = fz_eff * gy * alpha
        if s < _S_SMALL:
            dfx_dkappa = fz_eff * dfx0
        else:
            # d(fx0(s) kappa / s)/d kappa = fx0/s * (alpha/s)^2 + fx0'(s) * (kappa/s)^2
            wk = (kappa / s) ** 2
            dfx_dkappa = fz_eff * (gx * (1.0 - wk) + dfx0 * wk)
        dfx_domega = dfx_dkappa * dkappa_dvr * self.radius
        return TyreForces(fx, fy, -p.trail * fy, kappa, alpha_report, dfx_domega)
