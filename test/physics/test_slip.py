"""Slip kinematics shared by the practical-slip tyre models."""

from __future__ import annotations

import pytest

from vehicle_sim.physics.slip import practical_slip


@pytest.mark.parametrize(
    ('vx', 'omega_r', 'kappa'),
    [
        (20.0, 22.0, 2.0 / 22.0),  # traction: (wR - v)/|wR|
        (20.0, 18.0, -2.0 / 20.0),  # braking: (wR - v)/|v|
        (0.0, 0.0, 0.0),
        (0.0, 1.0, 1.0),  # spinning at standstill
        (0.05, 0.0, -0.5),  # v_eps = 0.1 floor
        (-10.0, -11.0, -1.0 / 11.0),  # reversing, driving backwards
    ],
)
def test_practical_slip(vx: float, omega_r: float, kappa: float) -> None:
    assert practical_slip(vx, omega_r, 0.1)[0] == pytest.approx(kappa, rel=1e-12, abs=1e-15)
