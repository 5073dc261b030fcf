"""CPython's ``math.hypot`` of two numbers, bit for bit, compiled by numba for the batch
engine's kernel (:mod:`~vehicle_sim.physics.batch_kernel`): numba's own ``math.hypot`` differs
in the last bit.

The port of ``math_hypot`` and its ``vector_norm``: the terms scaled by a power of two taken
from the exponent bits (no ``frexp``/``ldexp`` call), their exact squares by one fused
multiply-add (``llvm.fma``, as CPython's ``dl_mul``), the square root corrected once. The
normal range is inlined into its callers; the rest (subnormal and huge terms) is a call.
Also the kernel's two ways to compile a function (called, or inlined into its callers).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numpy as np
from numba import njit, types
from numba.extending import intrinsic

_DBL_MIN = 2.2250738585072014e-308
_NORMAL = 2044  # the largest biased exponent whose 2**-e and 2**e are normal
F = TypeVar('F', bound=Callable[..., Any])


def _compiled(func: F) -> F:
    """``func`` compiled by numba: no fast-math (IEEE operations in the source's order), NumPy's
    division semantics (a division by zero is inf or NaN, no check), cached on disk."""
    return cast(F, njit(cache=True, error_model='numpy')(func))


def _inlined(func: F) -> F:
    """``func`` as :func:`_compiled`, and inlined into its callers (numba's IR inlining)."""
    return cast(F, njit(cache=True, error_model='numpy', inline='always')(func))


@intrinsic
def _fma_intrinsic(typingctx: object, x: object, y: object, z: object) -> tuple[object, object]:
    """x * y + z rounded once (LLVM's ``llvm.fma``: the instruction, or the C library's)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context: object, builder: Any, signature: object, args: list[Any]) -> Any:
        return builder.fma(*args)

    return sig, codegen


fma = cast(Callable[[float, float, float], float], _fma_intrinsic)  # x * y + z, rounded once


@_inlined
def _square(x: float) -> tuple[float, float]:
    """x * x and its exact rounding error (CPython's ``dl_mul``: by fma)."""
    p = x * x
    return p, fma(x, x, -p)


@_inlined
def _norm(x: float, y: float, scale: float) -> float:
    """CPython's ``vector_norm`` of (x, y) >= 0 before its last division by ``scale`` = 2**-e,
    e the exponent of max(x, y) (math.frexp's)."""
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for term in (x, y):
        pr_hi, pr_lo = _square(term * scale)
        sm_hi = csum + pr_hi
        frac2 += (csum - sm_hi) + pr_hi
        csum = sm_hi
        frac1 += pr_lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    sq, err = _square(h)
    sm_hi = csum - sq  # dl_fast_sum(csum, -h * h)
    frac2 += (csum - sm_hi) - sq
    frac1 -= err
    rest = sm_hi - 1.0 + (frac1 + frac2)
    h += rest / (2.0 * h)
    return h


@_inlined
def _exponent(x: float) -> int:
    """The biased exponent field of x >= 0 (frexp's exponent + 1022)."""
    biased: int = np.float64(x).view(np.int64) >> 52
    return biased


@_inlined
def _scaled(x: float, y: float, biased: int) -> float:
    """:func:`_norm` of x, y >= 0 divided by its scale, for a biggest with its biased exponent
    in (0, _NORMAL]: 2**-e and 2**e from the exponent field (/ 2**-e: * 2**e)."""
    scale = np.int64((2045 - biased) << 52).view(np.float64)
    unscale: float = np.int64((biased + 1) << 52).view(np.float64)
    return _norm(x, y, scale) * unscale


@_inlined
def hypot(x: float, y: float) -> float:
    """``math.hypot(x, y)`` bit for bit (CPython's ``math_hypot`` of two numbers)."""
    x, y = abs(x), abs(y)
    if math.isinf(x) or math.isinf(y):
        return math.inf
    if math.isnan(x) or math.isnan(y):
        return math.nan
    biggest = y if y > x else x
    if biggest == 0.0:
        return 0.0
    biased = _exponent(biggest)
    if 0 < biased <= _NORMAL:
        return _scaled(x, y, biased)
    return _unusual(x, y, biggest, biased)


@_compiled
def _unusual(x: float, y: float, biggest: float, biased: int) -> float:
    """:func:`hypot` of x, y >= 0 (finite, not both 0) whose biggest, its biased exponent
    ``biased``, is outside the normal range of :func:`_scaled` (a call, not inlined: rare).

    The rest as CPython: frexp's e < -1023 (below 2**-1024), where ldexp(1.0, -e) would
    overflow, scaled to normal numbers first (CPython's hypot of them: its normal path); else
    2**-e for e = -1023, -1022 (subnormal), 1023, 1024 (2**1022 and above)."""
    if biggest < 2.0**-1024:
        x, y = x / _DBL_MIN, y / _DBL_MIN
        return _DBL_MIN * _scaled(x, y, _exponent(y if y > x else x))
    if biased == 0:
        scale = 2.0**1022 if biggest >= 2.0**-1023 else 2.0**1023
    else:
        scale = 2.0**-1023 if biased == 2045 else 2.0**-1024
    return _norm(x, y, scale) / scale
