"""Brush tyre in isolation: slopes, sliding limit, aligning moment, slip symmetry, edge cases."""

from __future__ import annotations

import math

import pytest

from vehicle_sim.physics.brush import BrushParams, BrushTyre

MU = 1.2
C_P = 9.0e6
C_Z = 250000.0
RADIUS = 0.3
FZ_LOADS = [2000.0, 4000.0, 1500.0 * 9.81 / 2.0, 10000.0]


@pytest.fixture
def tyre() -> BrushTyre:
    return BrushTyre(BrushParams(radius=RADIUS, c_z=C_Z, c_p=C_P, mu=MU))


def half_length(fz: float) -> float:
    """Contact half-length [m] of a rigid circle pressed in by rho = Fz / c_z (exercise 3)."""
    rho = fz / C_Z
    return math.sqrt(RADIUS**2 - (RADIUS - rho) ** 2)


def sliding_limit(fz: float) -> float:
    """|sigma| where full sliding starts, 3 mu Fz / (2 c_p a^2)."""
    return 3.0 * MU * fz / (2.0 * C_P * half_length(fz) ** 2)


def lateral(tyre: BrushTyre, alpha: float, fz: float, vx: float = 20.0):
    """Freely rolling wheel (omega = vx / r) at side-slip angle alpha [rad]."""
    return tyre.evaluate(vx, -vx * math.tan(alpha), fz, vx / RADIUS)


def longitudinal(tyre: BrushTyre, sigma_x: float, fz: float, vr: float = 20.0):
    """Pure longitudinal theoretical slip sigma_x = -(vx - vr) / vr at a fixed rolling speed vr."""
    return tyre.evaluate(vr * (1.0 - sigma_x), 0.0, fz, vr / RADIUS)


@pytest.mark.parametrize('fz', FZ_LOADS)
def test_contact_half_length_is_the_circle_chord(tyre: BrushTyre, fz: float) -> None:
    assert tyre.contact_half_length(fz) == pytest.approx(half_length(fz), rel=1e-12)


@pytest.mark.parametrize('fz', FZ_LOADS)
def test_cornering_stiffness_is_2_cp_a2(tyre: BrushTyre, fz: float) -> None:
    # Central difference at alpha = 1e-7: F = C s (1 - lambda + ...) with lambda = theta |s|
    # (theta ~ 10 here), so the relative truncation error is about theta * 1e-7 ~ 1e-6.
    alpha = 1e-7
    slope = (lateral(tyre, alpha, fz).fy - lateral(tyre, -alpha, fz).fy) / (2.0 * alpha)
    expected = 2.0 * C_P * half_length(fz) ** 2
    assert slope == pytest.approx(expected, rel=1e-5)
    assert tyre.cornering_stiffness(fz) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize('fz', FZ_LOADS)
@pytest.mark.parametrize('lam', [0.25, 0.5, 0.9])
def test_lateral_force_follows_the_brush_polynomial(
    tyre: BrushTyre, fz: float, lam: float
) -> None:
    alpha = math.atan(lam * sliding_limit(fz))
    expected = 3.0 * MU * fz * lam * (1.0 - lam + lam * lam / 3.0)
    # Only rounding separates the two evaluations.
    assert lateral(tyre, alpha, fz).fy == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize('fz', FZ_LOADS)
def test_full_sliding_starts_at_the_analytic_slip(tyre: BrushTyre, fz: float) -> None:
    alpha_sl = math.atan(sliding_limit(fz))
    below = lateral(tyre, math.atan(0.99 * sliding_limit(fz)), fz)
    assert abs(below.fy) < MU * fz
    # At lambda = 0.99 the polynomial gives mu Fz (1 - 0.01^3): within 1e-6 of saturation.
    assert abs(below.fy) == pytest.approx(MU * fz, rel=1e-5)
    for factor in (1.0, 1.001, 1.5, 3.0, 10.0):
        f = lateral(tyre, math.atan(factor * math.tan(alpha_sl)), fz)
        assert math.hypot(f.fx, f.fy) == pytest.approx(MU * fz, rel=1e-12)


@pytest.mark.parametrize('fz', FZ_LOADS)
def test_aligning_moment_vanishes_at_full_sliding(tyre: BrushTyre, fz: float) -> None:
    for factor in (1.001, 2.0, 10.0):
        f = lateral(tyre, math.atan(factor * sliding_limit(fz)), fz)
        assert f.mz == 0.0


@pytest.mark.parametrize('fz', FZ_LOADS)
@pytest.mark.parametrize('lam', [1e-6, 0.1, 0.5, 0.9])
def test_aligning_moment_is_negative_for_positive_alpha(
    tyre: BrushTyre, fz: float, lam: float
) -> None:
    alpha = math.atan(lam * sliding_limit(fz))
    f = lateral(tyre, alpha, fz)
    assert f.mz < 0.0
    a = half_length(fz)
    theta = 1.0 / sliding_limit(fz)
    expected = -MU * fz * a * theta * math.tan(alpha) * (1.0 - lam) ** 3
    assert f.mz == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize('fz', FZ_LOADS)
def test_pneumatic_trail_at_zero_slip_is_a_third_of_the_half_length(
    tyre: BrushTyre, fz: float
) -> None:
    # Parabolic pressure: trail a/3 at zero slip; at lambda = 1e-6 the correction is ~1e-6.
    f = lateral(tyre, math.atan(1e-6 * sliding_limit(fz)), fz)
    assert -f.mz / f.fy == pytest.approx(half_length(fz) / 3.0, rel=1e-5)


@pytest.mark.parametrize('alpha', [1e-4, 0.01, 0.05, 0.2, 0.8, 1.5])
def test_positive_alpha_gives_positive_lateral_force(tyre: BrushTyre, alpha: float) -> None:
    f = lateral(tyre, alpha, 4000.0)
    assert f.alpha == pytest.approx(alpha, rel=1e-12)
    assert f.fy > 0.0
    assert lateral(tyre, -alpha, 4000.0).fy == pytest.approx(-f.fy, rel=1e-12)


@pytest.mark.parametrize('fz', FZ_LOADS)
@pytest.mark.parametrize('sigma', [1e-4, 0.01, 0.05, 0.5 * sliding_limit(4000.0), 0.3, 0.9])
def test_force_is_odd_in_theoretical_longitudinal_slip(
    tyre: BrushTyre, fz: float, sigma: float
) -> None:
    # The brush force is a function of sigma = -V_s / V_r only, so at a fixed V_r driving and
    # braking with equal |sigma_x| give equal and opposite Fx (up to rounding of vx).
    drive = longitudinal(tyre, sigma, fz)
    brake = longitudinal(tyre, -sigma, fz)
    assert drive.fx > 0.0
    assert brake.fx == pytest.approx(-drive.fx, rel=1e-9)
    assert drive.fy == brake.fy == 0.0


def test_force_is_not_odd_in_practical_slip(tyre: BrushTyre) -> None:
    # sigma_x = kappa / (1 + kappa): kappa = +-0.02 are |sigma| = 0.0196 and 0.0204 (both below
    # full sliding), so |Fx| differs by ~3 %: the symmetry is one of sigma, not of kappa.
    vx = 20.0
    fz = 4000.0
    drive = tyre.evaluate(vx, 0.0, fz, vx * 1.02 / RADIUS)
    brake = tyre.evaluate(vx, 0.0, fz, vx * 0.98 / RADIUS)
    assert drive.kappa == pytest.approx(0.02, rel=1e-9)
    assert brake.kappa == pytest.approx(-0.02, rel=1e-9)
    assert abs(brake.fx) > abs(drive.fx) * 1.01


@pytest.mark.parametrize('sigma', [-0.5, -0.05, 0.02, 0.3])
@pytest.mark.parametrize('vr', [1.0, 5.0, 40.0])
def test_force_depends_on_theoretical_slip_only(tyre: BrushTyre, sigma: float, vr: float) -> None:
    assert longitudinal(tyre, sigma, 4000.0, vr).fx == pytest.approx(
        longitudinal(tyre, sigma, 4000.0, 20.0).fx, rel=1e-9
    )


@pytest.mark.parametrize('fz', [0.0, -1.0, -1e4])
@pytest.mark.parametrize('omega', [0.0, 50.0, 80.0])
def test_no_load_means_no_force(tyre: BrushTyre, fz: float, omega: float) -> None:
    f = tyre.evaluate(20.0, -1.0, fz, omega)
    assert (f.fx, f.fy, f.mz, f.dfx_domega) == (0.0, 0.0, 0.0, 0.0)
    assert math.isfinite(f.kappa) and math.isfinite(f.alpha)


@pytest.mark.parametrize('mu', [0.3, 1.2])
def test_a_load_whose_friction_limit_underflows_gives_no_force(mu: float) -> None:
    # 0.3 * 5e-324 rounds to 0: mu F_z is then no divisor (it was, a ZeroDivisionError).
    f = BrushTyre(BrushParams(mu=mu)).evaluate(20.0, 0.5, 5e-324, 60.0)
    assert (f.fx, f.fy, f.mz, f.dfx_domega) == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize('vsy', [0.0, 0.3, -2.0])
def test_standstill_is_finite(tyre: BrushTyre, vsy: float) -> None:
    f = tyre.evaluate(0.0, vsy, 4000.0, 0.0)
    assert all(math.isfinite(x) for x in f)
    assert abs(f.fy) <= MU * 4000.0 * (1.0 + 1e-12)
    if vsy == 0.0:
        assert (f.fx, f.fy, f.mz) == (0.0, 0.0, 0.0)
    else:
        assert f.alpha == pytest.approx(math.copysign(math.pi / 2, -vsy), rel=1e-12)


@pytest.mark.parametrize(
    ('vx', 'vsy', 'omega'),
    [
        (30.0, 0.0, 0.0),  # locked wheel
        (0.0, 0.0, 1000.0),  # spinning on the spot
        (20.0, -500.0, 20.0 / RADIUS),  # sliding sideways
        (-30.0, 5.0, 200.0),  # spinning forward while rolling backwards
        (1e4, 1e4, -1e4),
    ],
)
def test_huge_slip_saturates_at_mu_fz(
    tyre: BrushTyre, vx: float, vsy: float, omega: float
) -> None:
    f = tyre.evaluate(vx, vsy, 4000.0, omega)
    assert math.hypot(f.fx, f.fy) == pytest.approx(MU * 4000.0, rel=1e-12)
    assert f.mz == 0.0


def test_locked_wheel_force_opposes_the_sliding_velocity(tyre: BrushTyre) -> None:
    f = tyre.evaluate(20.0, -1.0, 4000.0, 0.0)
    assert f.fx < 0.0 and f.fy > 0.0
    assert f.fy / f.fx == pytest.approx(-1.0 / 20.0, rel=1e-12)


@pytest.mark.parametrize(
    ('vx', 'vsy', 'omega'),
    [
        (20.0, -0.5, 1.02 * 20.0 / RADIUS),  # adhesion + sliding, driving
        (10.0, 0.2, 0.98 * 10.0 / RADIUS),  # adhesion + sliding, braking
        (20.0, 0.0, 0.5 * 20.0 / RADIUS),  # full sliding
        (2.0, -0.05, 2.01 / RADIUS),  # low speed, stiff
        (0.2, 0.0, 0.3 / RADIUS),  # regularised rolling speed (|V_r| < v_eps)
        (-10.0, 0.3, -1.01 * 10.0 / RADIUS),  # rolling backwards
    ],
)
def test_dfx_domega_matches_central_difference(
    tyre: BrushTyre, vx: float, vsy: float, omega: float
) -> None:
    # Smooth points (no kink at lambda = 1, |V_r| = v_eps or sigma = 0 within h): the central
    # difference error is O(h^2 f''') ~ 1e-8 relative for h = 1e-5 omega.
    h = 1e-5 * abs(omega)
    fd = (
        tyre.evaluate(vx, vsy, 4000.0, omega + h).fx - tyre.evaluate(vx, vsy, 4000.0, omega - h).fx
    ) / (2.0 * h)
    assert tyre.evaluate(vx, vsy, 4000.0, omega).dfx_domega == pytest.approx(
        fd, rel=1e-6, abs=1e-6
    )


def test_free_rolling_longitudinal_stiffness(tyre: BrushTyre) -> None:
    # dFx/domega = C r / V_x at sigma = 0 (dsigma_x/dV_r = 1 / V_x), the stiffness behind the
    # wheel-spin time constant.
    fz, vx = 4000.0, 15.0
    f = tyre.evaluate(vx, 0.0, fz, vx / RADIUS)
    assert f.fx == 0.0
    assert f.dfx_domega == pytest.approx(2.0 * C_P * half_length(fz) ** 2 * RADIUS / vx, rel=1e-12)
