"""Step responses against analytic first- and second-order responses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle_sim.analysis import step_response

DT = 1e-3
T_STEP = 1.0


def time_grid(duration: float) -> np.ndarray:
    return np.round(np.arange(int(round(duration / DT)) + 1) * DT, 12)


@pytest.mark.parametrize('tau', [0.05, 0.2, 0.5])
def test_first_order_rise_time_is_ln9_tau(tau: float) -> None:
    t = time_grid(T_STEP + 20 * tau + 1.0)
    s = np.clip(t - T_STEP, 0.0, None)
    response = step_response.step_response(t, 0.3 * (1.0 - np.exp(-s / tau)), T_STEP)
    # ln 9 = 2.197; linear interpolation between 1 ms samples errs by ~dt^2/(8 tau) << 1e-3 tau
    assert response.rise_time == pytest.approx(math.log(9.0) * tau, rel=1e-3)
    assert response.overshoot_pct == pytest.approx(0.0, abs=1e-6)
    assert response.steady == pytest.approx(0.3, rel=1e-6)


@pytest.mark.parametrize('zeta', [0.2, 0.5, 0.7])
def test_second_order_overshoot(zeta: float) -> None:
    wn = 10.0
    wd = wn * math.sqrt(1.0 - zeta**2)
    t = time_grid(T_STEP + 10.0)
    s = np.clip(t - T_STEP, 0.0, None)
    y = 1.0 - np.exp(-zeta * wn * s) / math.sqrt(1.0 - zeta**2) * np.sin(wd * s + math.acos(zeta))
    response = step_response.step_response(t, -0.1 * y, T_STEP)  # negative step: sign-independent
    expected = 100.0 * math.exp(-zeta * math.pi / math.sqrt(1.0 - zeta**2))
    # the sampled peak lies within dt/2 of pi/wd: relative error ~(wd dt)^2/8 ~ 1e-5
    assert response.overshoot_pct == pytest.approx(expected, abs=0.01)


def test_step_response_without_change_is_undefined() -> None:
    t = time_grid(3.0)
    response = step_response.step_response(t, np.full_like(t, 0.5), T_STEP)
    assert response.rise_time is None
    assert response.overshoot_pct is None
