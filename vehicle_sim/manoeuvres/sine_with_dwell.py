"""The sine with dwell (FMVSS 126 / UN R140) and its slowly increasing steer, as pure functions
of sampled signals (SI units, numpy arrays).

Sign conventions as everywhere (ISO 8855, left positive); functions that look for a magnitude
take |.| themselves, so a left or right test gives the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.signal import find_peaks

from vehicle_sim.errors import AnalysisError
from vehicle_sim.manoeuvres.linear_fit import G, fit_line

FloatArray = NDArray[np.float64]
# Sine with dwell: the 0.3 g steer angle is fitted between 0.1 g and 0.375 g of the slowly
# increasing steer (a window around 0.3 g, above the noise of a test and inside the linear
# range); pass limits of the yaw-rate ratios 1.0 s and 1.75 s after the end of steer.
SIS_TARGET = 0.3 * G
SIS_FIT = (0.1 * G, 0.375 * G)
RATIO_TIMES_S = (1.0, 1.75)
RATIO_LIMITS = (0.35, 0.20)
# FMVSS 126 responsiveness: lateral displacement of the CG 1.07 s after the beginning of steer.
DISPLACEMENT_TIME_S = 1.07
# A steer below this [rad] is "no steer" when finding the beginning and end of steer.
STEER_EPS_RAD = 1e-6


def steer_at_lateral_acceleration(
    steer: FloatArray,
    ay: FloatArray,
    target: float = SIS_TARGET,
    fit_range: tuple[float, float] = SIS_FIT,
) -> float:
    """|steer| [rad] that gives |ay| = ``target`` [m/s^2] in a slowly increasing steer: a
    straight line |steer| against |ay| fitted over ``fit_range`` [m/s^2], taken at the target.
    Only samples before the |ay| peak count (the rising part).

    Args:
        steer: Road-wheel steer [rad].
        ay: Lateral acceleration [m/s^2].
        target: The |ay| [m/s^2] the steer is taken at.
        fit_range: |ay| range of the fit [m/s^2].

    Returns:
        The |steer| [rad] at ``target``.

    Raises:
        AnalysisError: |ay| stays below the fit range, or too few samples in it."""
    steer, ay = np.abs(np.asarray(steer, np.float64)), np.abs(np.asarray(ay, np.float64))
    rising = np.arange(ay.size) <= int(np.argmax(ay))
    if ay.max() < fit_range[1]:
        raise AnalysisError(
            f'steer_at_lateral_acceleration: |ay| reaches {ay.max():.3f} m/s^2, below the fit '
            f'range {fit_range[0]:.3f}..{fit_range[1]:.3f} m/s^2: steer further'
        )
    keep = rising & (ay >= fit_range[0]) & (ay <= fit_range[1])
    fit = fit_line(ay, steer, keep, 'steer_at_lateral_acceleration')
    return fit.intercept + fit.slope * target


@dataclass(frozen=True)
class SineDwell:
    """Sine-with-dwell result: beginning and end of steer [s], the yaw-rate peak [rad/s] after the
    steer changed sign, the ratios r(t_end + 1.0 s)/peak and r(t_end + 1.75 s)/peak [-] (None:
    the run ends earlier), the pass verdict and the lateral displacement [m] at BOS + 1.07 s."""

    t_begin: float
    t_end: float
    yaw_rate_peak: float
    ratio_1_0: float | None
    ratio_1_75: float | None
    passed: bool | None
    lateral_displacement: float | None


def steer_span(t: FloatArray, steer: FloatArray, eps: float = STEER_EPS_RAD) -> tuple[int, int]:
    """Indices of the first non-zero steer and of the first zero steer after the last
    non-zero one (the beginning and completion of steer).

    Args:
        t: Sample times [s].
        steer: Road-wheel steer [rad].
        eps: |steer| [rad] below which it counts as zero.

    Returns:
        (begin, end) sample indices.

    Raises:
        AnalysisError: The steer never leaves zero."""
    moving = np.flatnonzero(np.abs(steer) > eps)
    if moving.size == 0:
        raise AnalysisError('sine_dwell: the steer never leaves zero')
    return int(moving[0]), min(int(moving[-1]) + 1, t.size - 1)


def _yaw_peak(r: FloatArray, steer: FloatArray, begin: int, end: int) -> float:
    """First peak of r in the direction of the second steer lobe, after the steer changed sign."""
    first = np.sign(steer[begin])
    flipped = np.flatnonzero(np.sign(steer[begin:end]) == -first)
    if flipped.size == 0:
        raise AnalysisError('sine_dwell: the steer never changes sign')
    start = begin + int(flipped[0])
    towards = -first * r[start:]
    peaks, _ = find_peaks(towards)
    peaks = peaks[towards[peaks] > 0.0]
    i = int(peaks[0]) if peaks.size else int(np.argmax(towards))
    return float(r[start + i])


def sine_dwell(
    t: FloatArray,
    steer: FloatArray,
    r: FloatArray,
    *,
    x: FloatArray | None = None,
    y: FloatArray | None = None,
    yaw: FloatArray | None = None,
) -> SineDwell:
    """Yaw-rate ratios of a sine with dwell run (t [s], steer [rad], r [rad/s]); with the pose
    (x, y [m], yaw [rad], odom) also the lateral displacement at BOS + 1.07 s, across the heading
    at the beginning of steer. Pass: both ratios within 35 % and 20 %.

    Args:
        t: Sample times [s].
        steer: Road-wheel steer [rad].
        r: Yaw rate [rad/s].
        x: CG x [m], odom frame (None: no displacement).
        y: CG y [m], odom frame.
        yaw: Heading [rad].

    Returns:
        Steer span, yaw-rate peak and ratios, verdict and displacement."""
    t, steer, r = (np.asarray(a, np.float64) for a in (t, steer, r))
    begin, end = steer_span(t, steer)
    peak = _yaw_peak(r, steer, begin, end)
    ratios = []
    for delay in RATIO_TIMES_S:
        when = t[end] + delay
        ratios.append(float(np.interp(when, t, r)) / peak if when <= t[-1] else None)
    passed = None
    if all(q is not None for q in ratios):
        passed = all(
            q is not None and q <= lim for q, lim in zip(ratios, RATIO_LIMITS, strict=True)
        )
    displacement = None
    when = t[begin] + DISPLACEMENT_TIME_S
    if x is not None and y is not None and yaw is not None and when <= t[-1]:
        dx, dy = np.interp(when, t, x) - x[begin], np.interp(when, t, y) - y[begin]
        displacement = float(-dx * np.sin(yaw[begin]) + dy * np.cos(yaw[begin]))
    return SineDwell(
        float(t[begin]), float(t[end]), peak, ratios[0], ratios[1], passed, displacement
    )
