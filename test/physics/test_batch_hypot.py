"""The array hypot equals math.hypot bit for bit: random inputs over many magnitudes, and the
inputs it hands to math.hypot itself (zeros, subnormals, huge, inf, nan)."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest

from vehicle_sim.physics.batch_hypot import hypot


def bits(values: np.ndarray) -> bytes:
    return struct.pack(f'{len(values)}d', *values.tolist())


def reference(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.array([math.hypot(a, b) for a, b in zip(x.tolist(), y.tolist(), strict=True)])


@pytest.mark.parametrize('seed', range(3))
def test_random_inputs_over_many_magnitudes(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = 200_000
    x = rng.standard_normal(n) * 10.0 ** rng.uniform(-150, 150, n)
    y = rng.standard_normal(n) * 10.0 ** rng.uniform(-150, 150, n)
    y[: n // 2] = x[: n // 2] * 10.0 ** rng.uniform(-20, 20, n // 2)  # close magnitudes
    assert bits(hypot(x, y)) == bits(reference(x, y))


def test_the_odd_inputs() -> None:
    odd = [0.0, -0.0, 5e-324, -3e-310, 2.2250738585072014e-308, 1e308, -1.7e308, math.inf,
           -math.inf, math.nan, 1.0, 3e-200]  # fmt: skip
    x = np.array([a for a in odd for _ in odd])
    y = np.array([b for _ in odd for b in odd])
    assert bits(hypot(x, y)) == bits(reference(x, y))


def test_a_slip_vector_that_np_hypot_rounds_otherwise() -> None:
    # np.hypot (the C library's) differs from math.hypot in the last bit for about 0.2 % of
    # inputs: find one, so this test shows why the port exists.
    rng = np.random.default_rng(7)
    x, y = rng.standard_normal(100_000), rng.standard_normal(100_000)
    differ = np.flatnonzero(np.hypot(x, y) != reference(x, y))
    assert len(differ)
    assert bits(hypot(x[differ], y[differ])) == bits(reference(x[differ], y[differ]))
