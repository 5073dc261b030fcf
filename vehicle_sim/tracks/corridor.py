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
the 365 grid points of the ISO 3888-2 track; this takes well under one. Both solvers run with
BLAS on one thread (:func:`one_blas_thread`): the QR's Q and the large products rounded
differently on one OpenBLAS thread and on two, which moved the nose-in line's points, and with
them a run's numbers, in the 14th digit.

Body slip (:class:`NoseIn`, optional): a cornering car's body is turned off the rear axle's path,
nose into the turn, by the rear axle's slip angle alpha(kappa) (a convex function of the
curvature for a tyre curve concave up to its peak). A body point d ahead of the rear axle moves
d alpha to the inside of the turn (small angles). Each line c_j + k_j kappa under alpha adds one
linear row per body point and side: y + d (c_j + k_j kappa) <= left on a left turn, mirrored on
the right. The rows hold wherever the true nose-in holds (the lines lie under alpha, and a line
below 0 on the turn's outside asks for nothing the plain row does not), so the body slip only
narrows the corridor by what the tyre needs. The outside corner's help (the nose leaves the
outer cone line) is not used.
"""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import AbstractContextManager
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def one_blas_thread() -> AbstractContextManager[Any]:
    """Within it, the loaded BLAS libraries (numpy's and scipy's OpenBLAS) run on one thread
    (:func:`threadpoolctl.threadpool_limits`): their results then do not depend on
    ``OPENBLAS_NUM_THREADS`` or ``OMP_NUM_THREADS``. Enter it after importing what loads them."""
    from threadpoolctl import threadpool_limits

    limits: AbstractContextManager[Any] = threadpool_limits(limits=1, user_api='blas')
    return limits


class NoseIn(NamedTuple):
    """The body's yaw off the rear axle's path, nose into the turn, at |curvature| kappa
    [1/m]: at least max(0, offsets[j] + slopes[j] kappa) [rad] for every j (lines under the
    convex alpha(kappa))."""

    offsets: tuple[float, ...]
    slopes: tuple[float, ...]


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
    for i, g, point in _body_points(x, gates, wheelbase):
        f = (point - x[i]) / (x[i + 1] - x[i])  # y at X = y_i (1 - f) + y_{i+1} f on segment i
        row = np.zeros(n)
        row[i], row[i + 1] = 1.0 - f, f
        rows.append(row)
        lo.append(g.right + half_width)
        hi.append(g.left - half_width)
    return np.array(rows).reshape(-1, n), np.array(lo), np.array(hi)


def _body_points(
    x: FloatArray, gates: Sequence[CorridorGate], wheelbase: float
) -> list[tuple[int, CorridorGate, float]]:
    """(segment i, gate, X [m]): the body's extreme points within a gate's section for the rear
    axle on segment i (the ends of x_i .. x_{i+1} + wheelbase clipped to the section)."""
    out = []
    for i in range(x.size - 1):
        for g in gates:
            first, last = max(x[i], g.start), min(x[i + 1] + wheelbase, g.end)
            if first <= last:
                out += [(i, g, float(p)) for p in ((first,) if first == last else (first, last))]
    return out


def nose_in_rows(
    x: FloatArray,
    gates: Sequence[CorridorGate],
    wheelbase: float,
    half_width: float,
    nose_in: NoseIn,
) -> tuple[FloatArray, FloatArray]:
    """Rows A (m, n) and bounds A y <= b [m]: the body's points, turned nose-in by the lines of
    ``nose_in`` about the rear axle, ``half_width`` inside both cone lines (:class:`NoseIn`).
    The lever d of a point X is X - x_{i+1} (the rear axle at the segment's far end: the
    shortest), the curvature of segment i the mean of the second differences at its ends.

    Args:
        x: Grid [m], uniform and increasing.
        gates: The coned sections.
        wheelbase: Rear to front axle [m].
        half_width: Half the body's width plus the margin [m].
        nose_in: The nose-in lines.

    Returns:
        (A, b) of the rows."""
    n, h = x.size, _grid(x)
    second = np.diff(np.eye(n), 2, axis=0) / h**2  # row j - 1: y'' at node j
    rows, bounds = [], []
    for i, g, point in _body_points(x, gates, wheelbase):
        d = point - x[i + 1]
        if d <= 0.0:
            continue
        f = (point - x[i]) / h
        row = np.zeros(n)
        row[i], row[i + 1] = 1.0 - f, f
        kappa = 0.5 * (second[max(i, 1) - 1] + second[min(i + 1, n - 2) - 1])
        for c, k in zip(nose_in.offsets, nose_in.slopes, strict=True):
            turned = row + d * k * kappa
            rows += [turned, -turned]
            bounds += [g.left - half_width - d * c, -(g.right + half_width + d * c)]
    return np.array(rows).reshape(-1, n), np.array(bounds)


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
    *,
    nose_in: NoseIn | None = None,
) -> float:
    """The least peak |y''| [1/m] any grid path (ends as :func:`smoothest_path`) with the body
    inside every gate can have: a linear programme (HiGHS, :func:`scipy.optimize.linprog`).

    Args:
        x: Grid [m], uniform and increasing.
        gates: The coned sections.
        wheelbase: Rear to front axle [m].
        half_width: Half the body's width plus the margin [m].
        y_start: Entry y [m].
        nose_in: The body slip (:func:`nose_in_rows`); None: none.

    Returns:
        The least peak curvature [1/m].

    Raises:
        ValueError: No path fits."""
    from scipy.optimize import linprog  # here, not above: loading a scenario needs no scipy

    with one_blas_thread():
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
        if nose_in is not None:
            turned, bound = nose_in_rows(x, gates, wheelbase, half_width, nose_in)
            column = np.zeros((turned.shape[0], 1))
            a_ub = np.vstack((a_ub, np.hstack((turned @ null, column))))
            b_ub = np.concatenate((b_ub, bound - turned @ fixed))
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
    *,
    nose_in: NoseIn | None = None,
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
        nose_in: The body slip (:func:`nose_in_rows`); None: none.

    Returns:
        y [m] at ``x``.

    Raises:
        ValueError: No path fits."""
    from scipy.linalg import qr, solve_triangular  # as in peak_curvature
    from scipy.optimize import nnls

    with one_blas_thread():
        h = _grid(x)
        null, fixed = _ends(x.size, y_start)
        second = np.diff(np.eye(x.size), 2, axis=0)  # (n - 2, n): y_{i-1} - 2 y_i + y_{i+1}
        q, r = qr(second @ null, mode='economic')
        c = q.T @ (second @ fixed)
        a, lo, hi = body_bounds(x, gates, wheelbase, half_width)
        if np.isfinite(max_curvature):
            cap = np.full(second.shape[0], max_curvature * h**2)
            a, lo = np.vstack((a, second)), np.concatenate((lo, -cap))
            hi = np.concatenate((hi, cap))
        g = np.vstack((a @ null, -(a @ null)))
        bound = np.concatenate((lo - a @ fixed, a @ fixed - hi))  # g z >= bound
        if nose_in is not None:
            turned, upper = nose_in_rows(x, gates, wheelbase, half_width, nose_in)
            g = np.vstack((g, -(turned @ null)))
            bound = np.concatenate((bound, turned @ fixed - upper))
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
