"""Magic Formula tyre against document 002 (shape, slope, surfaces) and the TyreModel rules."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vehicle_sim.errors import ParameterError
from vehicle_sim.physics.magic_formula import (
    K_DEFAULT,
    SURFACES,
    MagicFormulaParams,
    MagicFormulaSurface,
    MagicFormulaTyre,
    mf_curve_slope,
    mf_stiffness_factor,
    normalised_fx,
)

FZ = 4000.0
SLIP_GRID = np.linspace(0.0, 1.0, 200_001)


@pytest.fixture
def dry() -> MagicFormulaTyre:
    return MagicFormulaTyre(MagicFormulaParams(radius=0.3, trail=0.03))


def _peak(surface: MagicFormulaSurface) -> tuple[float, float]:
    y = normalised_fx(SLIP_GRID, surface.d, surface.c, surface.e)
    i = int(np.argmax(y))
    return float(y[i]), float(SLIP_GRID[i])


@pytest.mark.parametrize('name', list(SURFACES))
def test_peak_equals_d(name: str) -> None:
    # sin(...) reaches 1 inside 0 < s < 1 for every table surface; 5e-6 s grid -> ~1e-9 error.
    srf = SURFACES[name]
    peak, _ = _peak(srf)
    assert peak == pytest.approx(srf.d, rel=1e-6)


def test_dry_optimum_slip_matches_document() -> None:
    # Document 002 (Task 2E) quotes an optimum slip of 0.281 on dry asphalt; 0.005 covers its
    # rounding and the coarser slip grid of the document's Matlab search.
    _, s_peak = _peak(SURFACES['dry_asphalt'])
    assert s_peak == pytest.approx(0.281, abs=0.005)


def test_surfaces_ordered_dry_wet_ice() -> None:
    peaks = [_peak(SURFACES[n])[0] for n in ('dry_asphalt', 'wet_asphalt', 'ice')]
    assert peaks[0] > peaks[1] > peaks[2] > 0.0


@pytest.mark.parametrize('name', list(SURFACES))
def test_slope_at_zero_is_100_atan_k(name: str) -> None:
    srf = SURFACES[name]
    b = mf_stiffness_factor(srf.d, srf.c)
    expected = 100.0 * math.atan(K_DEFAULT)
    assert b * srf.c * srf.d == pytest.approx(expected, rel=1e-12)
    assert mf_curve_slope(0.0, srf.d, srf.c, srf.e, b) == pytest.approx(expected, rel=1e-12)
    # Secant over 1e-7: the curve's second derivative is 0 at s = 0, the cubic term ~1e-10 rel.
    h = 1e-7
    assert float(normalised_fx(h, srf.d, srf.c, srf.e)) / h == pytest.approx(expected, rel=1e-8)


def test_curve_is_odd() -> None:
    s = np.linspace(-1.0, 1.0, 41)
    y = normalised_fx(s, 1.0, 1.45, -4.0)
    np.testing.assert_allclose(y, -y[::-1], atol=1e-15)


@pytest.mark.parametrize('kappa', [-0.6, -0.2, -0.05, 0.05, 0.2, 0.6])
def test_pure_longitudinal_matches_curve(dry: MagicFormulaTyre, kappa: float) -> None:
    vx = 20.0
    omega = vx / (1.0 - kappa) / dry.radius if kappa > 0 else vx * (1.0 + kappa) / dry.radius
    f = dry.evaluate(vx, 0.0, FZ, omega)
    assert f.kappa == pytest.approx(kappa, rel=1e-12)
    assert f.fx == pytest.approx(FZ * float(normalised_fx(kappa, 1.0, 1.45, -4.0)), rel=1e-12)
    assert f.fy == 0.0
    assert math.copysign(1.0, f.fx) == math.copysign(1.0, kappa)


@pytest.mark.parametrize('alpha', [-0.3, -0.05, 0.02, 0.1, 0.4])
def test_pure_lateral_sign_and_peak(dry: MagicFormulaTyre, alpha: float) -> None:
    vx = 20.0
    f = dry.evaluate(vx, -vx * math.tan(alpha), FZ, vx / dry.radius)
    assert f.alpha == pytest.approx(alpha, rel=1e-12)
    assert math.copysign(1.0, f.fy) == math.copysign(1.0, alpha)
    assert abs(f.fy) <= 1.0 * FZ
    assert f.mz == pytest.approx(-0.03 * f.fy, rel=1e-12)
    assert f.fx == pytest.approx(0.0, abs=1e-9)


def test_lateral_slope_is_cornering_stiffness(dry: MagicFormulaTyre) -> None:
    alpha = 1e-6
    f = dry.evaluate(20.0, -20.0 * math.tan(alpha), FZ, 20.0 / dry.radius)
    assert f.fy / alpha == pytest.approx(15.0 * FZ, rel=1e-6)


def test_reversing_side_force_opposes_sliding(dry: MagicFormulaTyre) -> None:
    f = dry.evaluate(-10.0, 1.0, FZ, -10.0 / dry.radius)
    assert f.fy < 0.0
    assert f.alpha == pytest.approx(math.atan2(-1.0, -10.0))


@pytest.mark.parametrize(('kappa', 'alpha'), [(0.1, 0.05), (0.3, 0.2), (-0.5, -0.3), (0.9, 0.6)])
def test_combined_friction_limited(dry: MagicFormulaTyre, kappa: float, alpha: float) -> None:
    vx = 20.0
    omega = vx * (1.0 + kappa) / dry.radius if kappa < 0 else vx / (1.0 - kappa) / dry.radius
    combined = dry.evaluate(vx, -vx * math.tan(alpha), FZ, omega)
    pure = dry.evaluate(vx, 0.0, FZ, omega)
    assert math.hypot(combined.fx, combined.fy) <= 1.0 * FZ * (1 + 1e-12)
    assert abs(combined.fx) < abs(pure.fx)


@pytest.mark.parametrize(
    ('vx', 'vsy', 'omega'),
    [
        (20.0, 0.0, 70.0),  # traction, rising part
        (20.0, 0.0, 60.0),  # braking, rising part
        (20.0, -1.0, 72.0),  # combined
        (20.0, 0.0, 120.0),  # past the peak: negative slope
        (0.02, 0.0, 0.1),  # v_eps branch
        (-15.0, 0.5, -52.0),  # reversing, driving backwards
    ],
)
def test_dfx_domega_matches_finite_difference(
    dry: MagicFormulaTyre, vx: float, vsy: float, omega: float
) -> None:
    # Central difference with h = 1e-6 rad/s; smooth here (away from max() kinks): O(h^2).
    h = 1e-6
    fd = (dry.evaluate(vx, vsy, FZ, omega + h).fx - dry.evaluate(vx, vsy, FZ, omega - h).fx) / (
        2 * h
    )
    assert dry.evaluate(vx, vsy, FZ, omega).dfx_domega == pytest.approx(fd, rel=1e-5)


@pytest.mark.parametrize('omega', [60.0, 64.0, 66.6, 67.0, 70.0])
def test_dfx_domega_positive_in_linear_region(dry: MagicFormulaTyre, omega: float) -> None:
    assert dry.evaluate(20.0, 0.0, FZ, omega).dfx_domega > 0.0


@pytest.mark.parametrize('omega', [0.0, 20.0, 200.0])
def test_dfx_domega_negative_past_peak(dry: MagicFormulaTyre, omega: float) -> None:
    # True partial derivative: wheel_step clamps the destabilising negative part itself.
    assert dry.evaluate(20.0, 0.0, FZ, omega).dfx_domega < 0.0


@pytest.mark.parametrize('fz', [0.0, -100.0, -1e300])
def test_no_load_no_force(dry: MagicFormulaTyre, fz: float) -> None:
    f = dry.evaluate(10.0, -1.0, fz, 40.0)
    assert (f.fx, f.fy, f.mz, f.dfx_domega) == (0.0, 0.0, 0.0, 0.0)


def test_standstill_is_zero(dry: MagicFormulaTyre) -> None:
    f = dry.evaluate(0.0, 0.0, FZ, 0.0)
    assert (f.fx, f.fy, f.mz, f.kappa, f.alpha) == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert math.isfinite(f.dfx_domega) and f.dfx_domega > 0.0


finite = st.floats(allow_nan=False, allow_infinity=False)


@pytest.mark.parametrize('surface', list(SURFACES))
@given(vx=finite, vsy=finite, fz=finite, omega=finite)
def test_evaluate_always_finite(surface: str, vx: float, vsy: float, fz: float, omega: float):
    tyre = MagicFormulaTyre(MagicFormulaParams(surface=SURFACES[surface], trail=0.05))
    f = tyre.evaluate(vx, vsy, fz, omega)
    assert all(math.isfinite(x) for x in f)
    assert math.hypot(f.fx, f.fy) <= SURFACES[surface].d * max(fz, 0.0) * (1 + 1e-9) + 1e-9


@pytest.mark.parametrize(
    ('kwargs', 'field'),
    [
        ({'radius': 0.0}, 'radius'),
        ({'radius': -0.3}, 'radius'),
        ({'radius': math.nan}, 'radius'),
        ({'v_eps': 0.0}, 'v_eps'),
        ({'c_y': 2.5}, 'c_y'),
        ({'e_y': 1.5}, 'e_y'),
        ({'cornering_stiffness_per_load': -1.0}, 'cornering_stiffness_per_load'),
        ({'trail': -0.01}, 'trail'),
        ({'k': 0.0}, 'k'),
        ({'radius': 'big'}, 'radius'),
        ({'surface': 'dry'}, 'surface'),
    ],
)
def test_invalid_params_name_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ParameterError, match=rf'\.{field} = '):
        MagicFormulaParams(**kwargs)


@pytest.mark.parametrize(
    ('kwargs', 'field'),
    [({'d': 0.0}, 'd'), ({'c': 0.0}, 'c'), ({'c': 2.1}, 'c'), ({'e': 1.2}, 'e')],
)
def test_invalid_surface_names_the_field(kwargs: dict, field: str) -> None:
    values = {'d': 1.0, 'c': 1.45, 'e': -4.0} | kwargs
    with pytest.raises(ParameterError, match=rf'\.{field} = .*allowed'):
        MagicFormulaSurface('x', **values)
