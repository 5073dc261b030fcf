"""Wheel spin: Coulomb brake, the semi-implicit update's low-speed stability, the axle sum."""

from __future__ import annotations

import math

import pytest

from vehicle_sim.physics.brush import BrushParams, BrushTyre
from vehicle_sim.physics.wheel import Axle, AxleInput, wheel_step

RADIUS = 0.3
C_P = 9.0e6
C_Z = 250000.0
FZ = 1500.0 * 9.81 / 2.0  # static axle load of the exercise car [N]
IP = 2.0
DT = 1e-3


@pytest.fixture
def tyre() -> BrushTyre:
    return BrushTyre(BrushParams(radius=RADIUS, c_z=C_Z, c_p=C_P, mu=1.2))


@pytest.fixture
def axle(tyre: BrushTyre) -> Axle:
    return Axle(tyre, tyres=1, inertia=IP)


def slip_stiffness(fz: float) -> float:
    """C = 2 c_p a^2 [N] with a from the tyre deflection Fz / c_z."""
    rho = fz / C_Z
    return 2.0 * C_P * (RADIUS**2 - (RADIUS - rho) ** 2)


@pytest.mark.parametrize('drive', [-400.0, 0.0, 250.0, 499.0])
def test_brake_holds_a_stopped_wheel(drive: float) -> None:
    upd = wheel_step(0.0, 0.0, 1e4, drive, 500.0, IP, RADIUS, DT)
    assert upd.omega_next == 0.0
    assert upd.omega_dot == 0.0


@pytest.mark.parametrize('drive', [-400.0, 0.0, 400.0])
def test_brake_holds_a_stopped_wheel_on_a_standing_car(axle: Axle, drive: float) -> None:
    inp = AxleInput(0.0, 0.0, FZ, 0.0, drive, 500.0)
    omega = 0.0
    for _ in range(200):
        _, upd = axle.step(inp, omega, DT)
        omega = upd.omega_next
        assert omega == 0.0


@pytest.mark.parametrize('omega', [50.0, 0.5, -3.0])
@pytest.mark.parametrize('brake', [10.0, 1e3, 1e7])
def test_brake_never_reverses_a_spinning_wheel(omega: float, brake: float) -> None:
    upd = wheel_step(omega, 0.0, 0.0, 0.0, brake, IP, RADIUS, DT)
    assert upd.omega_next * omega >= 0.0
    assert abs(upd.omega_next) <= abs(omega)
    # Coulomb deceleration brake / Ip until it stops.
    expected = math.copysign(max(abs(omega) - DT * brake / IP, 0.0), omega)
    assert upd.omega_next == pytest.approx(expected, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize('brake', [100.0, 3000.0, 1e6])
def test_brake_never_reverses_a_rolling_wheel(axle: Axle, brake: float) -> None:
    vx = 20.0
    omega = vx / RADIUS
    for _ in range(500):
        _, upd = axle.step(AxleInput(vx, 0.0, FZ, 0.0, 0.0, brake), omega, DT)
        assert upd.omega_next >= 0.0
        omega = upd.omega_next


def test_wheel_step_is_exact_for_a_linear_tyre() -> None:
    # Backward Euler of Ip omega_dot = Md - r k (omega - w0): the linearisation is exact here.
    k, w0, md = 5e4, 60.0, 200.0
    omega = 70.0
    upd = wheel_step(omega, k * (omega - w0), k, md, 0.0, IP, RADIUS, DT)
    nxt = upd.omega_next
    assert IP * (nxt - omega) / DT == pytest.approx(md - RADIUS * k * (nxt - w0), rel=1e-12)


def explicit_euler(tyre: BrushTyre, vx: float, omega: float, steps: int) -> list[float]:
    """Reference: omega += dt (Md - Fx r) / Ip with Md = 0 and the tyre force at omega."""
    out = [omega]
    for _ in range(steps):
        fx = tyre.evaluate(vx, 0.0, FZ, omega).fx
        omega += DT * (0.0 - fx * RADIUS) / IP
        out.append(omega)
    return out


def semi_implicit(axle: Axle, vx: float, omega: float, steps: int) -> list[float]:
    out = [omega]
    inp = AxleInput(vx, 0.0, FZ, 0.0, 0.0, 0.0)
    for _ in range(steps):
        _, upd = axle.step(inp, omega, DT)
        omega = upd.omega_next
        out.append(omega)
    return out


def test_threshold_speed_of_explicit_euler() -> None:
    # tau = Ip Vx / (C r^2); explicit Euler is stable for dt < 2 tau, i.e. Vx > dt C r^2 / (2 Ip).
    v_threshold = DT * slip_stiffness(FZ) * RADIUS**2 / (2.0 * IP)
    assert 5.0 < v_threshold < 9.0


@pytest.mark.parametrize('vx', [2.0, 20.0])
def test_tyre_stiffness_behind_the_time_constant(tyre: BrushTyre, vx: float) -> None:
    f = tyre.evaluate(vx, 0.0, FZ, vx / RADIUS)
    tau = IP / (RADIUS * f.dfx_domega)
    assert tau == pytest.approx(IP * vx / (slip_stiffness(FZ) * RADIUS**2), rel=1e-12)


def test_explicit_euler_diverges_at_low_speed(tyre: BrushTyre) -> None:
    vx = 2.0
    free = vx / RADIUS
    # 1e-5 relative slip keeps the first steps linear: growth factor |1 - dt/tau| ~ 5.8 there.
    err = [w - free for w in explicit_euler(tyre, vx, free * (1.0 + 1e-5), 60)]
    for k in range(3):
        assert err[k + 1] * err[k] < 0.0
        assert abs(err[k + 1]) > 4.0 * abs(err[k])
    # Afterwards the saturating tyre bounds it, but it never settles.
    assert min(abs(e) for e in err[-20:]) > 100.0 * abs(err[0])


@pytest.mark.parametrize('vx', [2.0, 20.0])
@pytest.mark.parametrize('slip', [1e-5, 0.05])
def test_semi_implicit_update_converges(axle: Axle, vx: float, slip: float) -> None:
    free = vx / RADIUS
    err = [w - free for w in semi_implicit(axle, vx, free * (1.0 + slip), 200)]
    assert all(abs(b) < abs(a) for a, b in zip(err[:10], err[1:11], strict=False))
    assert abs(err[-1]) < 1e-9 * free
    if slip < 1e-3:
        # In the linear range the linearised backward Euler is exact: no overshoot. (At 5 % slip
        # and 2 m/s the brush is far from linear, lambda ~ 0.6, and it may overshoot once.)
        assert all(e >= 0.0 for e in err)


def test_explicit_euler_is_stable_at_20_m_s(tyre: BrushTyre) -> None:
    vx = 20.0
    free = vx / RADIUS
    err = [w - free for w in explicit_euler(tyre, vx, free * 1.01, 100)]
    # Growth factor 1 - dt/tau ~ 0.32 per step.
    assert all(abs(b) < abs(a) for a, b in zip(err[:20], err[1:21], strict=False))
    assert abs(err[-1]) < 1e-9 * free


def test_two_tyre_axle_sums_the_tyres(tyre: BrushTyre) -> None:
    two = Axle(tyre, tyres=2, inertia=IP)
    inp = AxleInput(20.0, -0.3, FZ, 500.0, 0.0, 0.0)
    omega = 1.01 * 20.0 / RADIUS
    left = tyre.evaluate(20.0, -0.3, 0.5 * FZ + 500.0, omega)
    right = tyre.evaluate(20.0, -0.3, 0.5 * FZ - 500.0, omega)
    f = two.forces(inp, omega)
    assert f.fx == left.fx + right.fx
    assert f.fy == left.fy + right.fy
    assert f.mz == left.mz + right.mz
    assert two.inertia == 2.0 * IP


def test_axle_force_is_the_end_of_step_force(axle: Axle) -> None:
    # The chassis receives fx + dfx/domega * d_omega, the force the wheel update used, so the
    # impulse on the wheel is Ip d_omega = dt (Md - r Fx - Mb) exactly.
    inp = AxleInput(20.0, 0.0, FZ, 0.0, 800.0, 100.0)
    omega = 1.005 * 20.0 / RADIUS
    f, upd = axle.step(inp, omega, DT)
    assert IP * upd.omega_dot == pytest.approx(800.0 - RADIUS * f.fx - 100.0, rel=1e-9)
