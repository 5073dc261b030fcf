"""Linear tyre: proportional forces, saturation at mu*Fz, signs and the TyreModel rules."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from vehicle_sim.errors import ParameterError
from vehicle_sim.physics.linear_tyre import LinearTyre, LinearTyreParams

C_ALPHA = 80_000.0
C_KAPPA = 100_000.0
FZ = 4000.0


@pytest.fixture
def free() -> LinearTyre:
    return LinearTyre(LinearTyreParams(c_alpha=C_ALPHA, c_kappa=C_KAPPA, radius=0.3, trail=0.04))


@pytest.fixture
def saturating() -> LinearTyre:
    return LinearTyre(LinearTyreParams(c_alpha=C_ALPHA, c_kappa=C_KAPPA, radius=0.3, mu=0.9))


@pytest.mark.parametrize('alpha', [-0.2, -0.01, 0.01, 0.2])
def test_lateral_force_is_linear_with_sign(free: LinearTyre, alpha: float) -> None:
    vx = 20.0
    f = free.evaluate(vx, -vx * math.tan(alpha), FZ, vx / free.radius)
    assert f.alpha == pytest.approx(alpha, rel=1e-12)
    assert f.fy == pytest.approx(C_ALPHA * alpha, rel=1e-12)
    assert math.copysign(1.0, f.fy) == math.copysign(1.0, alpha)
    assert f.mz == pytest.approx(-0.04 * f.fy, rel=1e-12)


@pytest.mark.parametrize('kappa', [-0.1, -0.01, 0.01, 0.1])
def test_longitudinal_force_is_linear_with_sign(free: LinearTyre, kappa: float) -> None:
    vx = 20.0
    omega = vx / (1.0 - kappa) / free.radius if kappa > 0 else vx * (1.0 + kappa) / free.radius
    f = free.evaluate(vx, 0.0, FZ, omega)
    assert f.kappa == pytest.approx(kappa, rel=1e-12)
    assert f.fx == pytest.approx(C_KAPPA * kappa, rel=1e-12)
    assert f.fy == 0.0


def test_driving_slip_gives_positive_fx(free: LinearTyre) -> None:
    assert free.evaluate(10.0, 0.0, FZ, 11.0 / free.radius).fx > 0.0
    assert free.evaluate(10.0, 0.0, FZ, 9.0 / free.radius).fx < 0.0


@pytest.mark.parametrize(('kappa', 'alpha'), [(0.2, 0.0), (0.0, 0.3), (0.1, 0.1), (-0.5, -0.2)])
def test_saturation_keeps_direction(saturating: LinearTyre, kappa: float, alpha: float) -> None:
    vx = 20.0
    omega = vx / (1.0 - kappa) / 0.3 if kappa > 0 else vx * (1.0 + kappa) / 0.3
    f = saturating.evaluate(vx, -vx * math.tan(alpha), FZ, omega)
    assert math.hypot(f.fx, f.fy) == pytest.approx(0.9 * FZ, rel=1e-12)
    assert math.atan2(f.fy, f.fx) == pytest.approx(
        math.atan2(C_ALPHA * alpha, C_KAPPA * kappa), abs=1e-12
    )


def test_below_saturation_unchanged(saturating: LinearTyre, free: LinearTyre) -> None:
    args = (20.0, -0.1, FZ, 20.1 / 0.3)
    assert saturating.evaluate(*args).fx == pytest.approx(free.evaluate(*args).fx, rel=1e-15)


@pytest.mark.parametrize(
    ('vx', 'vsy', 'omega'),
    [(20.0, 0.0, 67.0), (20.0, -0.5, 66.0), (0.02, 0.0, 0.2), (20.0, -5.0, 70.0), (-8.0, 0, -28)],
)
@pytest.mark.parametrize('tyre_name', ['free', 'saturating'])
def test_dfx_domega_matches_finite_difference(
    request: pytest.FixtureRequest, tyre_name: str, vx: float, vsy: float, omega: float
) -> None:
    # Central difference, h = 1e-6 rad/s, away from the slip and saturation kinks; abs=1e-5
    # covers round-off eps * fx / h ~ 1e-6 where the saturated derivative is exactly 0.
    tyre: LinearTyre = request.getfixturevalue(tyre_name)
    h = 1e-6
    fd = (tyre.evaluate(vx, vsy, FZ, omega + h).fx - tyre.evaluate(vx, vsy, FZ, omega - h).fx) / (
        2 * h
    )
    assert tyre.evaluate(vx, vsy, FZ, omega).dfx_domega == pytest.approx(fd, rel=1e-5, abs=1e-5)


@pytest.mark.parametrize('fz', [0.0, -1.0, -1e300])
def test_no_load_no_force(free: LinearTyre, fz: float) -> None:
    f = free.evaluate(10.0, -1.0, fz, 40.0)
    assert (f.fx, f.fy, f.mz, f.dfx_domega) == (0.0, 0.0, 0.0, 0.0)


finite = st.floats(allow_nan=False, allow_infinity=False)


@pytest.mark.parametrize('mu', [0.0, 1.0])
@given(vx=finite, vsy=finite, fz=finite, omega=finite)
def test_evaluate_always_finite(mu: float, vx: float, vsy: float, fz: float, omega: float):
    tyre = LinearTyre(LinearTyreParams(c_alpha=C_ALPHA, c_kappa=C_KAPPA, mu=mu, trail=0.05))
    f = tyre.evaluate(vx, vsy, fz, omega)
    assert all(math.isfinite(x) for x in f)
    if mu > 0.0:
        # 1e-300 absorbs the relative round-off of subnormal loads.
        assert math.hypot(f.fx, f.fy) <= mu * max(fz, 0.0) * (1 + 1e-12) + 1e-300


@pytest.mark.parametrize(
    ('kwargs', 'field'),
    [
        ({'c_alpha': 0.0}, 'c_alpha'),
        ({'c_alpha': math.inf}, 'c_alpha'),
        ({'c_kappa': -5.0}, 'c_kappa'),
        ({'radius': 0.0}, 'radius'),
        ({'mu': -0.5}, 'mu'),
        ({'mu': True}, 'mu'),
        ({'trail': 2.0}, 'trail'),
        ({'v_eps': -0.1}, 'v_eps'),
    ],
)
def test_invalid_params_name_the_field(kwargs: dict, field: str) -> None:
    values = {'c_alpha': C_ALPHA, 'c_kappa': C_KAPPA} | kwargs
    with pytest.raises(ParameterError, match=rf'LinearTyreParams\.{field} = .*allowed'):
        LinearTyreParams(**values)
