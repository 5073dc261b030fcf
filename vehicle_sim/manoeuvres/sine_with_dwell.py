"""The sine with dwell (FMVSS 126 / UN R140) and its slowly increasing steer, as pure functions
of sampled signals (SI units, numpy arrays; the steering-wheel angle SWA in deg, as the
standards state it).

The regulation's instants and figures (FMVSS 126 S5.2, S7.11): the beginning of steer (BOS) is
the first time |SWA| reaches 5 deg, the completion of steer (COS) the time SWA returns to zero
after the dwell, both linearly interpolated between samples; the yaw-rate ratios are r at
COS + 1.0 s and COS + 1.75 s over the first yaw-rate peak after SWA changed sign; the lateral
displacement is the double integral (trapezoidal) of the lateral acceleration at the CG from BOS
(lateral velocity and displacement zero there) to BOS + 1.07 s. SWA = steering ratio x the
road-wheel steer the runs record.

Sign conventions as everywhere (ISO 8855, left positive); functions that look for a magnitude
take |.| themselves, and displacements count along the first steer, so a left-right and a
right-left run give the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vehicle_sim.errors import AnalysisError
from vehicle_sim.manoeuvres.linear_fit import G, fit_line

FloatArray = NDArray[np.float64]
# Sine with dwell: the 0.3 g steer angle is fitted between 0.1 g and 0.375 g of the slowly
# increasing steer (a window around 0.3 g, above the noise of a test and inside the linear
# range); pass limits of the yaw-rate ratios 1.0 s and 1.75 s after COS (S5.2.1, S5.2.2).
SIS_TARGET = 0.3 * G
SIS_FIT = (0.1 * G, 0.375 * G)
RATIO_TIMES_S = (1.0, 1.75)
RATIO_LIMITS = (0.35, 0.20)
# FMVSS 126 responsiveness: lateral displacement of the CG 1.07 s after the beginning of steer.
DISPLACEMENT_TIME_S = 1.07
# FMVSS 126 S7.11: the beginning of steer is where |SWA| first reaches this [deg].
BOS_SWA_DEG = 5.0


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
    """Sine-with-dwell result: BOS and COS [s], the yaw-rate peak [rad/s] after SWA changed
    sign, the ratios r(COS + 1.0 s)/peak and r(COS + 1.75 s)/peak [-] (None: the run ends
    earlier), their verdict (S5.2.1 and S5.2.2; None without both ratios), the lateral
    displacement [m] at BOS + 1.07 s from the lateral acceleration (S7.11; None: the run ends
    earlier or no ay given) and the same offset from the odometry pose (None: no pose given),
    both along the first steer."""

    t_begin: float
    t_end: float
    yaw_rate_peak: float
    ratio_1_0: float | None
    ratio_1_75: float | None
    passed: bool | None
    lateral_displacement: float | None
    lateral_offset_odom: float | None = None


def steering_wheel_angle(steer: FloatArray, steering_ratio: float) -> FloatArray:
    """SWA [deg] of a road-wheel steer [rad]: ``steering_ratio`` [-] x steer, in degrees."""
    return np.degrees(np.asarray(steer, np.float64)) * steering_ratio


def _crossing(t: FloatArray, s: FloatArray, k: int, level: float) -> float:
    """Time [s] at which s reaches ``level`` between samples k - 1 and k (linear)."""
    if k == 0 or s[k] == s[k - 1]:
        return float(t[k])
    return float(t[k - 1] + (level - s[k - 1]) / (s[k] - s[k - 1]) * (t[k] - t[k - 1]))


def beginning_of_steer(t: FloatArray, swa: FloatArray, threshold: float = BOS_SWA_DEG) -> float:
    """BOS [s]: the first time |SWA| reaches ``threshold`` [deg], interpolated between samples.

    Args:
        t: Sample times [s].
        swa: Steering-wheel angle [deg].
        threshold: |SWA| [deg] that marks the beginning of steer.

    Returns:
        The time [s].

    Raises:
        AnalysisError: |SWA| never reaches the threshold."""
    mag = np.abs(np.asarray(swa, np.float64))
    above = np.flatnonzero(mag >= threshold)
    if above.size == 0:
        raise AnalysisError(
            f'sine_dwell: the steering-wheel angle never reaches {threshold:g} deg (largest '
            f'{mag.max(initial=0.0):.3g} deg): no beginning of steer'
        )
    return _crossing(np.asarray(t, np.float64), mag, int(above[0]), threshold)


def _second_lobe(swa: FloatArray) -> tuple[float, int]:
    """The first steer's sign and the index of the second lobe's peak (the dwell's start)."""
    moving = np.flatnonzero(np.abs(swa) >= BOS_SWA_DEG)
    if moving.size == 0:
        raise AnalysisError('sine_dwell: the steer never leaves zero')
    first = float(np.sign(swa[moving[0]]))
    back = -first * swa
    peak = int(np.argmax(back))
    if back[peak] <= 0.0:
        raise AnalysisError('sine_dwell: the steer never changes sign')
    return first, peak


def completion_of_steer(t: FloatArray, swa: FloatArray) -> float:
    """COS [s]: the time SWA returns to zero after the second lobe's peak (the dwell),
    interpolated between the last sample of that lobe and the first at or past zero.

    Args:
        t: Sample times [s].
        swa: Steering-wheel angle [deg] (any unit: only its zero matters).

    Returns:
        The time [s].

    Raises:
        AnalysisError: The steer never changes sign, or does not return to zero."""
    swa = np.asarray(swa, np.float64)
    first, peak = _second_lobe(swa)
    back = -first * swa
    returned = np.flatnonzero(back[peak:] <= 0.0)
    if returned.size == 0:
        raise AnalysisError('sine_dwell: the steer does not return to zero after the dwell')
    return _crossing(np.asarray(t, np.float64), back, peak + int(returned[0]), 0.0)


def _yaw_peak(r: FloatArray, swa: FloatArray) -> float:
    """First peak of r in the direction of the second steer lobe, after SWA changed sign."""
    from scipy.signal import find_peaks  # here, not above: analyse of other runs needs no scipy

    first, peak = _second_lobe(swa)
    flipped = np.flatnonzero(-first * swa[: peak + 1] > 0.0)
    start = int(flipped[0])
    towards = -first * r[start:]
    peaks, _ = find_peaks(towards)
    peaks = peaks[towards[peaks] > 0.0]
    i = int(peaks[0]) if peaks.size else int(np.argmax(towards))
    return float(r[start + i])


def lateral_displacement(
    t: FloatArray, ay: FloatArray, t_begin: float, delay: float = DISPLACEMENT_TIME_S
) -> float | None:
    """Lateral displacement [m] at ``t_begin + delay``: ay [m/s^2] integrated twice from
    ``t_begin`` [s] (velocity and displacement zero there), trapezoidal over the samples in
    between, ay interpolated at both ends (FMVSS 126 S7.11). None if the run ends earlier.

    Args:
        t: Sample times [s].
        ay: Lateral acceleration at the CG [m/s^2], body frame.
        t_begin: Start of the integration [s] (BOS).
        delay: Time after ``t_begin`` [s] the displacement is taken at.

    Returns:
        The displacement [m] (sign of ay), or None."""
    t, ay = np.asarray(t, np.float64), np.asarray(ay, np.float64)
    t_at = t_begin + delay
    if t_at > t[-1] or t_begin < t[0]:
        return None
    inner = t[(t > t_begin) & (t < t_at)]
    grid = np.concatenate(([t_begin], inner, [t_at]))
    a = np.interp(grid, t, ay)
    h = np.diff(grid)
    velocity = np.concatenate(([0.0], np.cumsum(0.5 * (a[1:] + a[:-1]) * h)))
    return float(np.sum(0.5 * (velocity[1:] + velocity[:-1]) * h))


def _odom_offset(
    t: FloatArray, pose: tuple[FloatArray, FloatArray, FloatArray], t_begin: float
) -> float | None:
    """Offset [m] of the CG at BOS + 1.07 s across the heading at BOS (odometry pose)."""
    x, y, yaw = (np.asarray(a, np.float64) for a in pose)
    when = t_begin + DISPLACEMENT_TIME_S
    if when > t[-1]:
        return None
    dx = np.interp(when, t, x) - np.interp(t_begin, t, x)
    dy = np.interp(when, t, y) - np.interp(t_begin, t, y)
    heading = float(np.interp(t_begin, t, yaw))
    return float(-dx * np.sin(heading) + dy * np.cos(heading))


def sine_dwell(
    t: FloatArray,
    steer: FloatArray,
    r: FloatArray,
    *,
    steering_ratio: float,
    ay: FloatArray | None = None,
    pose: tuple[FloatArray, FloatArray, FloatArray] | None = None,
) -> SineDwell:
    """The sine with dwell figures of one run (t [s], road-wheel steer [rad], r [rad/s]): BOS,
    COS, the yaw-rate ratios and their verdict (<= 35 % and <= 20 %); with ``ay`` the lateral
    displacement, with the ``pose`` the odometry's offset, both along the first steer.

    Args:
        t: Sample times [s].
        steer: Road-wheel steer [rad].
        r: Yaw rate [rad/s].
        steering_ratio: SWA / road-wheel steer [-].
        ay: Lateral acceleration at the CG [m/s^2], body frame (None: no displacement).
        pose: CG x, y [m] and heading [rad], odom frame (None: no odometry offset).

    Returns:
        BOS, COS, yaw-rate peak and ratios, verdict and displacements."""
    t, steer, r = (np.asarray(a, np.float64) for a in (t, steer, r))
    swa = steering_wheel_angle(steer, steering_ratio)
    t_begin = beginning_of_steer(t, swa)
    t_end = completion_of_steer(t, swa)
    peak = _yaw_peak(r, swa)
    ratios = []
    for delay in RATIO_TIMES_S:
        when = t_end + delay
        ratios.append(float(np.interp(when, t, r)) / peak if when <= t[-1] else None)
    passed = None
    if all(q is not None for q in ratios):
        passed = all(
            q is not None and q <= lim for q, lim in zip(ratios, RATIO_LIMITS, strict=True)
        )
    first, _ = _second_lobe(swa)
    displacement = None if ay is None else lateral_displacement(t, ay, t_begin)
    offset = None if pose is None else _odom_offset(t, pose, t_begin)
    return SineDwell(
        t_begin,
        t_end,
        peak,
        ratios[0],
        ratios[1],
        passed,
        None if displacement is None else first * displacement,
        None if offset is None else first * offset,
    )
