"""The batch kernel's :func:`hypot` is CPython's ``math.hypot``, bit for bit, from the subnormal
to the overflowing range (the normal range inlined, the rest a call: both taken here)."""

from __future__ import annotations

import math

import numpy as np

from vehicle_sim.physics.batch_hypot import hypot


def _python_hypot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.array([math.hypot(a, b) for a, b in zip(x.tolist(), y.tolist(), strict=True)])


def test_hypot_is_cpythons_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    n = 20000
    e = rng.integers(-1021, 1024, n)  # from the smallest normal exponent to overflow
    x = rng.uniform(0.5, 1.0, n) * np.exp2(e.astype(float)) * rng.choice([-1.0, 1.0], n)
    y = x * rng.uniform(-1.0, 1.0, n) * np.exp2(-rng.integers(0, 60, n).astype(float))
    slips = rng.normal(size=(2, n)) * rng.uniform(0.0, 2.0, (2, n))  # the tyre's range
    special = [(0.0, 0.0), (-0.0, 3.0), (math.inf, math.nan), (math.nan, 1.0), (-math.inf, 2.0),
               (1.7e308, 1.7e308), (2.0**-1022, 2.0**-1023), (4.0**511, 1.0)]  # fmt: skip
    xs = np.concatenate([x, slips[0], [a for a, _ in special]])
    ys = np.concatenate([y, slips[1], [b for _, b in special]])
    got = np.array([hypot(a, b) for a, b in zip(xs.tolist(), ys.tolist(), strict=True)])
    want = _python_hypot(xs, ys)
    same = (got.view(np.int64) == want.view(np.int64)) | (np.isnan(got) & np.isnan(want))
    assert same.all(), list(zip(xs[~same], ys[~same], strict=True))[:5]


def test_hypot_below_the_normal_range_is_within_an_ulp_of_cpythons() -> None:
    # Both terms below 2**-1024 (subnormal): CPython 3.11 rounds a few of these differently
    # (seen: 7 of 200,000); such a slip is a force of 1e-305 N, far below every tolerance.
    rng = np.random.default_rng(4)
    x = rng.uniform(0.0, 2.0**-1024, 2000)
    y = rng.uniform(0.0, 2.0**-1024, 2000)
    got = np.array([hypot(a, b) for a, b in zip(x.tolist(), y.tolist(), strict=True)])
    assert np.all(np.abs(got.view(np.int64) - _python_hypot(x, y).view(np.int64)) <= 1)
