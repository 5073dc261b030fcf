"""``math.hypot`` of two arrays elementwise, bit for bit: CPython's algorithm in NumPy.

``np.hypot`` (the C library's) differs from ``math.hypot`` in the last bit for about 0.2 % of
inputs, and the brush tyre's slip magnitude feeds back into the dynamics, where a spinning car
amplifies any difference. CPython (3.11 to 3.14) computes the two-term norm as
``vector_norm``: scale by a power of two, square exactly (Dekker's product: the same exact
error as its ``fma``), sum with compensation from 1.0, take the square root and correct it once
(``Modules/mathmodule.c``). The same float operations are done here on arrays; an input NumPy
cannot do that way (not finite, or a largest term below the normal range) is handed to
``math.hypot`` itself. ``test/physics/test_batch_hypot.py`` compares both on random inputs.

The two terms come stacked (:func:`norm`: one array of shape (2, ...)), so the scaling and the
exact squares of both are one NumPy call each; the split of a square's factor into two 26-bit
halves rounds the integer representation at bit 26 (two integer operations, where Veltkamp's
split takes three float ones). Any split into halves whose products are exact gives the same
exact rounding error, which is all the algorithm takes from it.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
_HALF = np.int64(1 << 26)  # half a unit of the 27 low bits of the significand
_HIGH = np.int64(-(1 << 27))  # keeps the sign, the exponent and 25 fraction bits
_NORMAL_K = 2044  # 2045 - biased exponent lies in 0..2044 for normal finite maxima


def _split(x: Array) -> tuple[Array, Array]:
    """x as hi + lo exactly, each with at most 26 significant bits (x rounded at bit 27)."""
    hi = ((x.view(np.int64) + _HALF) & _HIGH).view(np.float64)
    return hi, x - hi


def _square_error(x: Array, p: Array) -> Array:
    """The exact rounding error of ``p = x * x`` (Dekker's product; x finite, |x| < 2)."""
    hi, lo = _split(x)
    err: Array = ((hi * hi - p) + (hi + hi) * lo) + lo * lo
    return err


def hypot(x: Array, y: Array) -> Array:
    """sqrt(x**2 + y**2) elementwise, equal to ``math.hypot`` bit for bit."""
    return norm(np.stack((x, y)))


def norm(terms: Array) -> Array:
    """``math.hypot(terms[0], terms[1])`` elementwise, bit for bit (terms: shape (2, ...))."""
    with np.errstate(all='ignore'):  # the odd inputs' NaNs are replaced below
        return _norm(terms)


def _norm(terms: Array) -> Array:
    mag = np.abs(terms)
    big = np.maximum(mag[0], mag[1])
    # frexp's exponent is biased - 1022; ldexp(1.0, -that) has the exponent field 2045 - biased
    k = 2045 - (big.view(np.int64) >> 52)
    scale = (k << 52).view(np.float64)
    x = mag * scale
    p = x * x
    err = _square_error(x, p)
    p0, p1 = p[0], p[1]
    csum = 1.0 + p0  # dl_fast_sum(1.0, p0), then (csum, p1)
    lo1 = (1.0 - csum) + p0
    csum2 = csum + p1
    lo2 = (csum - csum2) + p1
    frac1 = err[0] + err[1]  # (0.0 + e0) + e1: the zero's sign cannot reach the result
    frac2 = lo1 + lo2
    h = np.sqrt((csum2 - 1.0) + (frac1 + frac2))
    ph = h * h
    eh = _square_error(h, ph)
    csum3 = csum2 - ph  # dl_fast_sum(csum, -h * h)
    lo3 = (csum2 - csum3) - ph
    rest = (csum3 - 1.0) + ((frac1 - eh) + (frac2 + lo3))
    out: Array = (h + rest / (h + h)) / scale
    # zero (math.hypot gives +0.0), subnormal (no power-of-two scale of this form),
    # >= 2**1023, inf or nan: math.hypot itself
    if np.maximum.reduce(k.view(np.uint64), axis=None) > _NORMAL_K:
        _odd(terms, big, k, out)
    return out


def _odd(terms: Array, big: Array, k: Array, out: Array) -> None:
    """0.0 where both terms are zero; ``math.hypot`` itself where the largest term is
    subnormal, huge or not finite."""
    zero = big == 0.0
    np.copyto(out, 0.0, where=zero)
    odd = (k.view(np.uint64) > _NORMAL_K) & ~zero
    if odd.any():
        x, y = terms[0], terms[1]
        for i in zip(*np.nonzero(odd), strict=True):
            out[i] = math.hypot(float(x[i]), float(y[i]))
