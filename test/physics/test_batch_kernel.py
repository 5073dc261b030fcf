"""The compiled kernel's pieces equal the scalar reference element by element, bit for bit.

The one-tyre brush axle step against :meth:`vehicle_sim.physics.wheel.Axle.step` (what the
tyre nodes call) on random inputs over every branch: adhesion and full sliding, zero slip, no
load, a regularised slip near a standing wheel, a locked or launched wheel whose force is
bounded, with and without brake torque and rolling resistance.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vehicle_sim.params import load_vehicle
from vehicle_sim.physics import batch
from vehicle_sim.physics.batch_kernel import axle_step
from vehicle_sim.physics.wheel import Axle, AxleInput

DT = 1e-3
N = 3000


def _axles(rng: np.random.Generator, offset: bool) -> list[Axle]:
    """N exercise-car front axles with random tyre parameters."""
    base = load_vehicle('ex4_car').front_tyre
    axles = []
    for _ in range(N):
        brush = dataclasses.replace(
            base.brush, mu=float(rng.uniform(0.3, 1.3)), v_eps=float(rng.uniform(0.2, 1.0))
        )
        params = dataclasses.replace(
            base,
            blocks={**base.blocks, 'brush': brush},
            inertia=float(rng.uniform(0.8, 3.0)),
            rolling_resistance_offset=0.01 if offset else 0.0,
        )
        axles.append(params.build())
    return axles


def _inputs(rng: np.random.Generator, brake: bool) -> dict[str, np.ndarray]:
    """N inputs: mostly rolling at random slips, some of every other branch."""
    vx = rng.uniform(-5.0, 40.0, N)
    omega = vx / 0.3 * (1.0 + rng.normal(0.0, 0.05, N))  # slips of a few percent
    kind = rng.integers(0, 8, N)
    omega = np.where(kind == 1, vx / 0.3, omega)  # no longitudinal slip
    omega = np.where(kind == 2, rng.uniform(-1.0, 1.0, N), omega)  # near standing
    omega = np.where(kind == 3, vx / 0.3 * rng.uniform(0.0, 3.0, N), omega)  # lock, spin
    vsy = rng.normal(0.0, 1.0, N) * np.abs(vx) * 0.05
    vsy = np.where(kind == 1, 0.0, vsy)  # zero slip
    vsy = np.where(kind == 4, vx * rng.uniform(-0.5, 0.5, N), vsy)  # full sliding
    fz = rng.uniform(2000.0, 9000.0, N)
    fz = np.where(kind == 5, rng.choice([0.0, -100.0], N), fz)  # off the ground
    drive = np.where(
        (kind == 6) | (kind == 5), rng.uniform(-3000.0, 3000.0, N), 0.0
    )  # 5: in the air
    brake_torque = rng.uniform(0.0, 3000.0, N) * (kind == 7) if brake else np.zeros(N)
    return {'vx': vx, 'vsy': vsy, 'fz': fz, 'drive': drive, 'brake': brake_torque,
            'omega': omega}  # fmt: skip


def _steps(axles: list[Axle], x: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, int]:
    """(kernel, reference) outputs per element (fx, fy, mz, kappa, alpha, omega next) and how
    many elements had their force bounded (a large wheel-speed change)."""
    got, want, bounded = np.empty((N, 6)), np.empty((N, 6)), 0
    for j, axle in enumerate(axles):
        names = ('vx', 'vsy', 'fz', 'drive', 'brake', 'omega')
        vx, vsy, fz, drive, brake, omega = (float(x[k][j]) for k in names)
        got[j] = axle_step(tuple(batch._tyre(axle)), vx, vsy, fz, drive, brake, omega, DT)
        forces, upd = axle.step(AxleInput(vx, vsy, fz, 0.0, drive, brake), omega, DT)
        want[j] = (*forces[:5], upd.omega_next)
        start = axle.forces(AxleInput(vx, vsy, fz, 0.0, drive, brake), omega)
        bounded += forces.fx != start.fx + start.dfx_domega * (upd.omega_next - omega)
    return got, want, bounded


@pytest.mark.parametrize(('seed', 'resist'), [(0, False), (1, True), (2, 'offset')])
def test_every_branch_of_the_axle_step_equals_the_reference(seed: int, resist: bool | str) -> None:
    rng = np.random.default_rng(seed)
    axles = _axles(rng, offset=resist == 'offset')
    x = _inputs(rng, brake=resist is True)
    got, want, bounded = _steps(axles, x)
    assert got.tobytes() == want.tobytes()
    # The inputs cover every branch (else the equality could hold on the common path alone).
    vr = np.array([a.radius for a in axles]) * x['omega']
    assert np.mean(np.abs(vr) < 0.2) > 0.02  # regularised
    assert np.mean(x['fz'] <= 0.0) > 0.02  # off the ground
    assert np.mean((x['vsy'] == 0.0) & (x['vx'] == vr)) > 0.02  # zero slip
    assert np.mean(got[:, 2] == 0.0) > 0.05  # mz = 0: full sliding (or no load)
    assert bounded > 10
