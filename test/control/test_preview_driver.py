"""The optimal preview driver: its law against the linear model's algebra, its limits, its
determinism, and its closed loop on a straight path against the linear closed loop."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from scipy.linalg import expm

from vehicle_sim.control.interface import Observation
from vehicle_sim.control.preview_driver import (
    PreviewDriver,
    PreviewDriverParams,
    expm_small,
    matmul_fixed,
    preview_responses,
)
from vehicle_sim.control.spec import ControllerSpec, PathSpec
from vehicle_sim.errors import SimulationError
from vehicle_sim.params import load_vehicle
from vehicle_sim.physics.linear_bicycle import VEHICLE_1, HandlingVehicle, state_space
from vehicle_sim.runner import run
from vehicle_sim.tracks.path import Path, straight

from .conftest import scenario

MAX_STEER, PEAK_SLIP = 0.6, 0.1


def driver(path: Path, params: PreviewDriverParams | None = None) -> PreviewDriver:
    return PreviewDriver(
        path,
        params or PreviewDriverParams(),
        model=VEHICLE_1,
        max_steering_angle=MAX_STEER,
        front_peak_slip=PEAK_SLIP,
    )


def gain_matrix(model: HandlingVehicle, u: float, params: PreviewDriverParams) -> np.ndarray:
    """K with delta = -K z (z = [y, yaw, v, r] in odom) on the straight path y = 0, small
    angles: the path's offset at preview point i is -(y + (u tau_i - b) yaw) and the free
    response C Phi_i [0, 0, v, r], so delta = sum g_i (e_i - f_i) / sum g_i^2 is linear in z."""
    phis, gammas = preview_responses(model, u, params.preview_time, params.preview_points)
    c = np.array([1.0, -model.b, 0.0, 0.0])
    g = gammas @ c
    taus = params.preview_time / params.preview_points * np.arange(1, params.preview_points + 1)
    rows = np.zeros((params.preview_points, 4))
    rows[:, 0], rows[:, 1] = 1.0, u * taus - model.b
    rows += (phis @ np.diag([0.0, 0.0, 1.0, 1.0])).transpose(0, 2, 1) @ c
    return (g @ rows) / (g @ g)


def test_an_offset_on_a_straight_path_is_answered_in_proportion() -> None:
    """Heading along y = 0, at rest in yaw and slip, ``y`` off it: the free response is 0, every
    previewed offset is -y, so delta = -y sum g_i / sum g_i^2 exactly."""
    params = PreviewDriverParams()
    _, gammas = preview_responses(VEHICLE_1, 20.0, params.preview_time, params.preview_points)
    g = gammas @ np.array([1.0, -VEHICLE_1.b, 0.0, 0.0])
    for y in (0.01, -0.02):
        law = driver(straight())
        steer = law.update(Observation(0.0, 30.0, y, 0.0, 20.0, 0.0, 0.0)).steering_angle
        assert steer == pytest.approx(-y * g.sum() / (g @ g), rel=1e-9)


def test_preview_responses_are_the_model_s_exact_discretisation() -> None:
    u, horizon, points = 15.0, 0.5, 5
    phis, gammas = preview_responses(VEHICLE_1, u, horizon, points)
    a2, b2 = state_space(VEHICLE_1, u)
    # One step of the full 4-state model by a fine Euler integration, as a check of the blocks.
    z, dt = np.array([0.0, 0.0, 0.3, 0.1]), 1e-5
    zs = z.copy()
    for _ in range(round(horizon / points / dt)):
        dz = np.array([zs[2] + u * zs[1], zs[3], *(a2 @ zs[2:] + b2 * 0.02)])
        zs = zs + dt * dz
    assert phis[0] @ z + gammas[0] * 0.02 == pytest.approx(zs, rel=1e-3, abs=1e-7)
    assert phis[-1] == pytest.approx(np.linalg.matrix_power(phis[0], points), rel=1e-9)


@pytest.mark.parametrize('u', [1.0, 8.0, 30.0])
@pytest.mark.parametrize('step', [0.01, 0.03, 0.5])
def test_the_series_exponential_is_scipy_s(u: float, step: float) -> None:
    a2, b2 = state_space(VEHICLE_1, u)
    full = np.zeros((5, 5))
    full[0, 1], full[0, 2], full[1, 3] = u, 1.0, 1.0
    full[2:4, 2:4], full[2:4, 4] = a2, b2
    expected = expm(full * step)
    assert expm_small(full * step) == pytest.approx(expected, rel=1e-12, abs=1e-14)


def observations() -> list[Observation]:
    rng = np.random.default_rng(7)
    out = []
    for _ in range(300):
        x, y, yaw = rng.uniform(0, 60), rng.uniform(-3, 3), rng.uniform(-0.6, 0.6)
        u, v, r = rng.uniform(2, 40), rng.uniform(-3, 3), rng.uniform(-1.5, 1.5)
        out.append(Observation(0.0, x, y, yaw, u, v, r))
    return out


def lane_change_path() -> Path:
    xs = np.linspace(-50.0, 150.0, 401)
    return Path(list(zip(xs, 1.75 * (1 + np.tanh((xs - 50.0) / 8.0)), strict=True)))


def test_the_steer_stays_within_the_steer_and_tyre_limits() -> None:
    law = driver(lane_change_path())
    for obs in observations():
        steer = law.update(obs).steering_angle
        assert abs(steer) <= MAX_STEER
        alpha = steer - (obs.v + VEHICLE_1.a * obs.r) / obs.u
        if abs(steer) < MAX_STEER:  # the tyre limit is applied before the steer limit
            assert abs(alpha) <= PEAK_SLIP + 1e-12


def test_the_answer_is_a_function_of_the_observation() -> None:
    """The same observations give the same floats in any order, after a reset, from another
    instance: no time, no randomness, the projection cursor only a search hint."""
    obs = observations()
    first = [driver(lane_change_path()).update(o) for o in obs]
    law = driver(lane_change_path())
    again = [law.update(o) for o in reversed(obs)][::-1]
    law.reset()
    third = [law.update(o) for o in obs]
    assert first == again == third


def test_on_a_straight_path_the_loop_converges_as_the_linear_closed_loop() -> None:
    """Handling vehicle 1 with linear tyres at constant speed (the linear model's own car) starts
    0.05 m right of a straight path: the simulated offset at each tick follows the linear
    closed loop z_{k+1} = Phi z_k + Gamma delta_{k-1}, delta_k = -K z_k (one period of delay:
    the answer to tick k acts from tick k + 1), and dies out."""
    offset, u = 0.05, 20.0
    s = scenario(
        vehicle='handling_vehicle1_linear',
        duration=4.0,
        initial={'u': u},
        controllers=[{'type': 'preview_driver', 'path': {'type': 'straight', 'y0': offset}}],
    )
    result = run(s)
    params = PreviewDriverParams()
    model = load_vehicle('handling_vehicle1_linear')
    spec = s.controllers[0]
    assert isinstance(spec, ControllerSpec) and isinstance(spec.path, PathSpec)
    k_gain = gain_matrix(VEHICLE_1, u, params)
    period = s.control.period * s.dt
    phi, gamma = preview_responses(VEHICLE_1, u, period, 1)
    z, delayed = np.array([-offset, 0.0, 0.0, 0.0]), 0.0
    predicted = []
    for _ in range(round(s.duration / period)):
        predicted.append(z[0])
        answer = -k_gain @ z
        z = phi[0] @ z + gamma[0] * delayed
        delayed = answer
    ticks = np.arange(len(predicted)) * s.control.period
    simulated = result.columns['y'][ticks] - offset
    assert model.chassis.constant_speed
    assert np.max(np.abs(simulated - np.array(predicted))) < 0.02 * offset
    assert abs(simulated[-1]) < 0.01 * offset


def test_a_pose_where_the_geometry_overflows_is_a_simulation_error() -> None:
    """1e308 m behind the path, the previewed offsets are inf and NaN: no finite steer, a
    SimulationError naming the pose, never NaN (read as "not commanding") nor another exception
    (an exactly rounded sum, math.fsum, raises ValueError on inf - inf)."""
    with pytest.raises(SimulationError, match=r'no finite steer at \(-1e\+308, 0\.0\)'):
        driver(lane_change_path()).update(Observation(0.0, -1e308, 0.0, 0.0, 20.0, 0.0, 0.0))


def test_matmul_fixed_sums_each_product_in_order_k() -> None:
    """Bit for bit the products a_ik b_kj added one after the other, k = 0, 1, ..., for the
    shapes the driver multiplies (a stack by a matrix, a matrix by a column); values of very
    different magnitudes, so another order would round differently."""
    rng = np.random.default_rng(3)
    for shape_a, shape_b in (((5, 5), (5, 5)), ((4, 5, 5), (5, 5)), ((3, 2), (2, 1))):
        a = rng.standard_normal(shape_a) * 10.0 ** rng.integers(-8, 8, shape_a)
        b = rng.standard_normal(shape_b) * 10.0 ** rng.integers(-8, 8, shape_b)
        ordered = a[..., :, :1] * b[..., :1, :]
        for k in range(1, a.shape[-1]):
            ordered = ordered + a[..., :, k : k + 1] * b[..., k : k + 1, :]
        assert np.array_equal(matmul_fixed(a, b), ordered)
        assert matmul_fixed(a, b) == pytest.approx(a @ b, rel=1e-12, abs=1e-300)


# A closed-loop run of the shipped preview scenario: its columns' bytes, hashed.
RUN_HASH = """
import hashlib
import numpy as np
from vehicle_sim.runner import run
from vehicle_sim.scenario import load_scenario
columns = run(load_scenario('iso3888_double_lane_change_preview')).columns
digest = hashlib.sha256()
for name in sorted(columns):
    digest.update(name.encode() + np.ascontiguousarray(columns[name], dtype=np.float64).tobytes())
print(digest.hexdigest())
"""


def test_the_preview_scenario_s_numbers_do_not_depend_on_the_blas_threads() -> None:
    """The same bits on one BLAS thread and on two (OpenBLAS and OpenMP settings, read when
    numpy loads, so each run is a fresh interpreter): the preview driver multiplies without
    BLAS, the optimal line's solvers run on one thread whatever the setting."""
    runs = [
        subprocess.Popen(
            [sys.executable, '-c', RUN_HASH],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, 'OPENBLAS_NUM_THREADS': threads, 'OMP_NUM_THREADS': threads},
        )
        for threads in ('1', '2')
    ]
    outputs = [child.communicate(timeout=240) for child in runs]
    for child, (_, err) in zip(runs, outputs, strict=True):
        assert child.returncode == 0, err
    assert outputs[0][0] == outputs[1][0] != ''
