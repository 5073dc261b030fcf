"""The array brush step equals the reference axle step element by element, bit for bit.

The reference is :meth:`vehicle_sim.physics.wheel.Axle.step` of a one-tyre brush axle (what
the tyre nodes call). Random inputs over every branch: adhesion and full sliding (the common
path), zero slip, and the elements off it (no load, a regularised slip near a standing wheel,
a locked or launched wheel whose force is bounded), with and without brake torque and rolling
resistance (the free-wheel path). Equal bytes except the sign of a zero force: the array
path may give -0.0 where the reference gives 0.0 (equal values, which no sum keeps).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from vehicle_sim.params import load_vehicle
from vehicle_sim.physics.batch_brush import AxleIO, BrushArrays, axle_step
from vehicle_sim.physics.wheel import Axle, AxleInput

DT = 1e-3
N = 4000


def _axles(rng: np.random.Generator, offset: bool) -> list[list[Axle]]:
    """Two rows (front, rear) of N exercise-car axles with random tyre parameters."""
    car = load_vehicle('ex4_car')
    rows = []
    for base in (car.front_tyre, car.rear_tyre):
        row = []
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
            row.append(params.build())
        rows.append(row)
    return rows


def _inputs(rng: np.random.Generator, brake: bool) -> dict[str, np.ndarray]:
    """(2, N) inputs: mostly rolling at random slips, some of every other branch."""
    shape = (2, N)
    vx = rng.uniform(-5.0, 40.0, shape)
    omega = vx / 0.3 * (1.0 + rng.normal(0.0, 0.05, shape))  # slips of a few percent
    kind = rng.integers(0, 8, shape)
    omega = np.where(kind == 1, vx / 0.3, omega)  # no longitudinal slip
    omega = np.where(kind == 2, rng.uniform(-1.0, 1.0, shape), omega)  # near standing
    omega = np.where(kind == 3, vx / 0.3 * rng.uniform(0.0, 3.0, shape), omega)  # lock, spin
    vsy = rng.normal(0.0, 1.0, shape) * np.abs(vx) * 0.05
    vsy = np.where(kind == 1, 0.0, vsy)  # zero slip
    vsy = np.where(kind == 4, vx * rng.uniform(-0.5, 0.5, shape), vsy)  # full sliding
    fz = rng.uniform(2000.0, 9000.0, shape)
    fz = np.where(kind == 5, rng.choice([0.0, -100.0], shape), fz)  # off the ground
    drive = np.where(kind == 6, rng.uniform(-3000.0, 3000.0, shape), 0.0)
    brake_torque = rng.uniform(0.0, 3000.0, shape) * (kind == 7) if brake else np.zeros(shape)
    return {'vx': vx, 'vsy': vsy, 'fz': fz, 'drive': drive, 'brake': brake_torque,
            'omega': omega}  # fmt: skip


def _reference(axles: list[list[Axle]], x: dict[str, np.ndarray]) -> np.ndarray:
    out = np.empty((4, 2, N))
    for i in range(2):
        for j, axle in enumerate(axles[i]):
            inp = AxleInput(x['vx'][i, j], x['vsy'][i, j], x['fz'][i, j], 0.0,
                            x['drive'][i, j], x['brake'][i, j])  # fmt: skip
            forces, upd = axle.step(inp, float(x['omega'][i, j]), DT)
            out[:, i, j] = forces.fx, forces.fy, forces.mz, upd.omega_next
    return out


@pytest.mark.parametrize(('seed', 'resist'), [(0, False), (1, True), (2, 'offset')])
def test_every_branch_equals_the_reference_axle_step(seed: int, resist: bool | str) -> None:
    rng = np.random.default_rng(seed)
    axles = _axles(rng, offset=resist == 'offset')
    x = _inputs(rng, brake=resist is True)
    slip = np.stack((np.empty((2, N)), x['vsy'], x['vx']))
    got = np.empty((4, 2, N))
    io = AxleIO(slip, x['fz'], x['drive'], x['brake'], x['omega'], *got)
    with np.errstate(all='ignore'):
        axle_step(BrushArrays.of(axles), io, DT, resists=bool(resist))
    want = _reference(axles, x)
    assert np.array_equal(got, want)
    same_bits = got.view(np.int64) == want.view(np.int64)
    assert np.all(same_bits | ((got == 0.0) & (want == 0.0)))
    assert np.array_equal(slip[0], x['vx'] - 0.3 * x['omega'])  # vx - vr, for the slips


def test_the_inputs_cover_the_common_path_and_every_branch_off_it() -> None:
    # Without these the comparison above could pass on the common path alone.
    rng = np.random.default_rng(1)
    axle = _axles(rng, offset=False)[0][0]
    x = _inputs(rng, brake=True)
    vr = 0.3 * x['omega']
    sigma = np.hypot(x['vx'] - vr, x['vsy']) / np.maximum(np.abs(vr), 1e-9)
    fz = x['fz']
    params = axle.tyre.params  # type: ignore[attr-defined]
    a2 = np.minimum(fz / params.c_z, 0.3) * (0.6 - np.minimum(fz / params.c_z, 0.3))
    with np.errstate(all='ignore'):
        lam = 2.0 * params.c_p * a2 / (3.0 * 1.2 * fz) * sigma
    assert np.mean(lam >= 1.0) > 0.02  # full sliding
    assert np.mean(lam < 1.0) > 0.3  # adhesion
    assert np.mean(fz <= 0.0) > 0.02  # off the ground
    assert np.mean(np.abs(vr) < 0.2) > 0.02  # regularised
    assert np.mean((x['vsy'] == 0.0) & (x['vx'] == vr)) > 0.02  # zero slip
    assert np.mean(x['brake'] > 0.0) > 0.05
    bounded = 0  # the force bounded by the end-of-step force after a large wheel-speed change
    for j in range(N):
        inp = AxleInput(x['vx'][0, j], x['vsy'][0, j], fz[0, j], 0.0, x['drive'][0, j],
                        x['brake'][0, j])  # fmt: skip
        omega = float(x['omega'][0, j])
        forces, upd = axle.step(inp, omega, DT)
        start = axle.forces(inp, omega)
        bounded += forces.fx != start.fx + start.dfx_domega * (upd.omega_next - omega)
    assert bounded > 10
