"""``math.hypot`` of two arrays elementwise, bit for bit: CPython's algorithm in NumPy.

``np.hypot`` (the C library's) differs from ``math.hypot`` in the last bit for about 0.2 % of
inputs, and the brush tyre's slip magnitude feeds back into the dynamics, where a spinning car
amplifies any difference. CPython (3.11 to 3.14) computes the two-term norm as
``vector_norm``: scale by a power of two, square exactly (Dekker's product: the same exact
error as its ``fma``), sum with compensation from 1.0, take the square root and correct it once
(``Modules/mathmodule.c``). The same float operations are done here on arrays; an input NumPy
cannot do that way (not finite, or a largest term below the normal range) is handed to
``math.hypot`` itself. ``test/physics/test_batch_hypot.py`` compares both on random inputs.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
_SPLIT = 134217729.0  # 2**27 + 1: Veltkamp's split of a double into two 26-bit halves


def _square(x: Array) -> tuple[Array, Array]:
    """x * x and its exact rounding error (Dekker's product, exact for |x| < 1)."""
    p = x * x
    t = _SPLIT * x
    hi = t - (t - x)
    lo = x - hi
    err = ((hi * hi - p) + 2.0 * hi * lo) + lo * lo
    return p, err


def _fast_sum(a: Array | float, b: Array) -> tuple[Array, Array]:
    """a + b and its exact error, for |a| >= |b| (CPython's ``dl_fast_sum``)."""
    x = a + b
    return x, (a - x) + b


def hypot(x: Array, y: Array) -> Array:
    """sqrt(x**2 + y**2) elementwise, equal to ``math.hypot`` bit for bit."""
    with np.errstate(all='ignore'):  # the odd inputs' NaNs are replaced below
        return _hypot(x, y)


def _hypot(x: Array, y: Array) -> Array:
    big = np.maximum(np.abs(x), np.abs(y))
    biased = big.view(np.int64) >> 52  # the exponent field: big = 1.f 2**(biased - 1023)
    # frexp's exponent is biased - 1022; ldexp(1.0, -that) has the exponent field 2045 - biased
    scale = ((2045 - biased) << 52).view(np.float64)
    csum: Array | float = 1.0
    frac1: Array | float = 0.0
    frac2: Array | float = 0.0
    for term in (x, y):
        pr_hi, pr_lo = _square(np.abs(term) * scale)
        csum, sm_lo = _fast_sum(csum, pr_hi)
        frac1 = frac1 + pr_lo
        frac2 = frac2 + sm_lo
    h = np.sqrt(csum - 1.0 + (frac1 + frac2))
    pr_hi, pr_lo = _square(h)
    csum, sm_lo = _fast_sum(csum, -pr_hi)
    rest = csum - 1.0 + ((frac1 - pr_lo) + (frac2 + sm_lo))
    out: Array = (h + rest / (2.0 * h)) / scale
    # zero (math.hypot gives +0.0), subnormal (no power-of-two scale of this form),
    # >= 2**1023, inf or nan: math.hypot itself
    odd = (biased == 0) | (biased >= 2046)
    if odd.any():
        out[big == 0.0] = 0.0
        for i in np.flatnonzero(odd & (big != 0.0)):
            out.flat[i] = math.hypot(float(x.flat[i]), float(y.flat[i]))
    return out
