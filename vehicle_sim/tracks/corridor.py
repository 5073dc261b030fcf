"""The smoothest path through a corridor of cone gates: least y'' energy, the body kept inside.

The path is the rear axle's, y(x) on a grid of spacing h from ``x0`` on, as pure pursuit
tracks the rear axle. The body is the axles' rectangle the lane-change analysis checks
(:mod:`vehicle_sim.manoeuvres.lane_change`): the rear axle on the path, the front axle
``wheelbase`` ahead along the path's tangent, ``half_width`` to either side. On the grid segment
i (slope s_i) the body's centre line is the straight y_i + (X - x_i) s_i for X from x_i to
x_{i+1} + wheelbase, so within a gate's section its extremes lie at the ends of that span
clipped to the section: two points per segment and gate, each linear in y_i, y_{i+1}, kept
``half_width`` inside both cone lines. Small-angle geometry: the heading is the path's (no
body slip), the body's sides at x are taken half_width from its centre line in y (they are
half_width / cos psi: 0.005 m short at psi = 0.1 rad, 0.037 m at the ISO 3888-2 line's
steepest, 0.28 rad, W = 1.8 m, mostly between the lanes): the margin added to the half width
covers both.

Problem: minimise sum (y_{i-1} - 2 y_i + y_{i+1})^2 (the curvature energy, y' small) subject to
those bounds, y_0 = y_1 = ``y_start`` (on the entry line, heading 0) and y_{n-2} = y_{n-1}
(heading 0 at the end). A quadratic programme, solved exactly and deterministically as a
least-distance programme (Lawson and Hanson, Solving Least Squares Problems, 1974, ch. 23):
the free y as z, the energy |R z + c|^2 through the QR factor of the second differences, so
w = R z + c gives min |w| s.t. M w >= b, which is one non-negative least-squares problem
(:func:`scipy.optimize.nnls`). A general solver (SLSQP, trust-constr) took 20 to 100 s here for
the 365 grid points of the ISO 3888-2 track; this takes well under one.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import qr, solve_triangular
from scipy.optimize import linprog, nnls

FloatArray = NDArray[np.float64]


class CorridorGate(NamedTuple):
    """A coned section: x from ``start`` to ``end`` [m], cone lines ``right`` < ``left`` [m]."""

    start: float
    end: float
    right: float
    left: float


def body_bounds(
    x: FloatArray, gates: Sequence[CorridorGate], wheelbase: float, half_width: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Rows A (m, n) and bounds lo <= A y <= hi [m]: the body's centre line ``half_width``
    inside each gate's cone lines, for the rear axle on every segment of the grid ``x``.

    Args:
        x: Grid [m], uniform and increasing.
        gates: The coned sections.
        wheelbase: Rear to front axle [m].
        half_width: Half the body's width plus the margin [m].

    Returns:
        (A, lo, hi) of the bounds."""
    n = x.size
    rows, lo, hi = [], [], []
    for i in range(n - 1):
        h = x[i + 1] - x[i]
        for g in gates:
            first, last = max(x[i], g.start), min(x[i + 1] + wheelbase, g.end)
            if first > last:
                continue
            for point in (first,) if first == last else (first, last):
                f = (point - x[i]) / h  # y at X = y_i (1 - f) + y_{i+1} f along segment i
                row = np.zeros(n)
                row[i], row[i + 1] = 1.0 - f, f
                rows.append(row)
                lo.append(g.right + half_width)
                hi.append(g.left - half_width)
    return np.array(rows).reshape(-1, n), np.array(lo), np.array(hi)


def _ends(n: int, y_start: float) -> tuple[FloatArray, FloatArray]:
    """(N, y_fixed) with y = N z + y_fixed for the free z = y_2 .. y_{n-2}: y_0 = y_1 =
    ``y_start``, y_{n-1} = y_{n-2} (heading 0 at both ends)."""
    null = np.zeros((n, n - 3))
    null[2 : n - 1, :] = np.eye(n - 3)
    null[n - 1, n - 4] = 1.0
    fixed = np.zeros(n)
    fixed[:2] = y_start
    return null, fixed


def _grid(x: FloatArray) -> float:
    """The spacing [m] of a uniform increasing grid of at least 5 points; ValueError if not."""
    steps = np.diff(x)
    if x.size < 5 or np.any(steps <= 0.0) or np.ptp(steps) > 1e-9 * steps[0]:
        raise ValueError('corridor: need a uniform increasing grid of at least 5 points')
    return float(steps[0])


def peak_curvature(
    x: FloatArray,
    gates: Sequence[CorridorGate],
    wheelbase: float,
    half_width: float,
    y_start: float = 0.0,
) -> float:
    """The least peak |y''| [1/m] any grid path (ends as :func:`smoothest_path`) with the body
    inside every gate can have: a linear programme (HiGHS, :func:`scipy.optimize.linprog`).

    Args:
        x: Grid [m], uniform and increasing.
        gates: The coned sections.
        wheelbase: Rear to front axle [m].
        half_width: Half the body's width plus the margin [m].
        y_start: Entry y [m].

    Returns:
        The least peak curvature [1/m].

    Raises:
        ValueError: No path fits."""
    h = _grid(x)
    null, fixed = _ends(x.size, y_start)
    a, lo, hi = body_bounds(x, gates, wheelbase, half_width)
    d = np.diff(np.eye(x.size), 2, axis=0) / h**2
    k = d.shape[0]
    dn, an = d @ null, a @ null
    ones, zeros = np.ones((k, 1)), np.zeros((an.shape[0], 1))
    a_ub = np.vstack(
        (
            np.hstack((dn, -ones)),
            np.hstack((-dn, -ones)),
            np.hstack((an, zeros)),
            np.hstack((-an, zeros)),
        )
    )
    b_ub = np.concatenate((-d @ fixed, d @ fixed, hi - a @ fixed, a @ fixed - lo))
    cost = np.zeros(a_ub.shape[1])
    cost[-1] = 1.0
    res = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=(None, None), method='highs')
    if res.status != 0:
        raise ValueError(f'corridor: no path keeps the body inside every gate ({res.message})')
    return float(np.asarray(res.x)[-1])


def smoothest_path(
    x: FloatArray,
    gates: Sequence[CorridorGate],
    wheelbase: float,
    half_width: float,
    y_start: float = 0.0,
    max_curvature: float = np.inf,
) -> FloatArray:
    """y [m] at the grid ``x`` (uniform, increasing) of least curvature energy with the body
    (:func:`body_bounds`) inside every gate and |y''| <= ``max_curvature`` [1/m], starting at
    ``y_start`` with heading 0 and ending with heading 0. ValueError if no path fits.

    Args:
        x: Grid [m], uniform and increasing.
        gates: The coned sections.
        wheelbase: Rear to front axle [m].
        half_width: Half the body's width plus the margin [m].
        y_start: Entry y [m].
        max_curvature: Largest |y''| allowed [1/m].

    Returns:
        y [m] at ``x``.

    Raises:
        ValueError: No path fits."""
    h = _grid(x)
    null, fixed = _ends(x.size, y_start)
    second = np.diff(np.eye(x.size), 2, axis=0)  # (n - 2, n): y_{i-1} - 2 y_i + y_{i+1}
    q, r = qr(second @ null, mode='economic')
    c = q.T @ (second @ fixed)
    a, lo, hi = body_bounds(x, gates, wheelbase, half_width)
    if np.isfinite(max_curvature):
        cap = np.full(second.shape[0], max_curvature * h**2)
        a, lo, hi = np.vstack((a, second)), np.concatenate((lo, -cap)), np.concatenate((hi, cap))
    g = np.vstack((a @ null, -(a @ null)))
    bound = np.concatenate((lo - a @ fixed, a @ fixed - hi))  # g z >= bound
    m = solve_triangular(r, g.T, trans='T').T  # g R^-1
    b = bound + m @ c
    e = np.vstack((m.T, b[None, :]))
    f = np.zeros(e.shape[0])
    f[-1] = 1.0
    u, _ = nnls(e, f, maxiter=50 * e.shape[1])
    resid = e @ u - f
    if abs(resid[-1]) < 1e-12:
        raise ValueError('corridor: no path keeps the body inside every gate')
    w = -resid[:-1] / resid[-1]
    z = solve_triangular(r, w - c)
    return null @ z + fixed
