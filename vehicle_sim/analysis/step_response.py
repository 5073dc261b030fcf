"""A step response and the means it is measured with: the 10-90 % rise time and overshoot of a
signal after a step, its first crossing of a level and its mean over a final window. Times
in s, values in the signal's unit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

STEADY_WINDOW_S = 1.0  # [s] the final window a steady value is the mean of


@dataclass(frozen=True)
class StepResponse:
    """10-90 % rise time [s] and overshoot [%] of ``y`` after ``t_step`` (None if undefined)."""

    initial: float
    steady: float
    rise_time: float | None
    overshoot_pct: float | None


def first_crossing(t: FloatArray, y: FloatArray, level: float, start: int = 0) -> float | None:
    """First time [s] at or after index ``start`` where ``y`` reaches ``level`` (rising from
    below), linearly interpolated between samples; None if never.

    Args:
        t: Sample times [s].
        y: Samples.
        level: The level, in y's unit.
        start: First index searched.

    Returns:
        The crossing time [s], or None."""
    above = np.nonzero(y[start:] >= level)[0]
    if above.size == 0:
        return None
    i = start + int(above[0])
    if i == start or y[i - 1] >= level:
        return float(t[i])
    frac = (level - y[i - 1]) / (y[i] - y[i - 1])
    return float(t[i - 1] + frac * (t[i] - t[i - 1]))


def steady_mean(
    t: FloatArray, y: FloatArray, t_end: float, window: float = STEADY_WINDOW_S
) -> float:
    """Mean of ``y`` over ``(t_end - window, t_end]`` (at least the last sample before t_end).

    Args:
        t: Sample times [s].
        y: Samples.
        t_end: End of the window [s].
        window: Length of the window [s].

    Returns:
        The mean, in y's unit."""
    mask = (t > t_end - window) & (t <= t_end)
    if not np.any(mask):
        mask = t == t[t <= t_end][-1]
    return float(np.mean(y[mask]))


def step_response(
    t: FloatArray,
    y: FloatArray,
    t_step: float,
    t_end: float | None = None,
    window: float = STEADY_WINDOW_S,
) -> StepResponse:
    """10-90 % rise time and overshoot of the response ``y(t)`` to a step at ``t_step`` [s].

    Initial value: the last sample before the step; steady value: mean over the final
    ``window`` [s] up to ``t_end``. Overshoot = max excursion beyond the steady value as a
    percentage of the step change (0 if none). None for a change below 1e-12 in ``y`` units.

    Args:
        t: Sample times [s], increasing.
        y: The response.
        t_step: Time of the step [s].
        t_end: End of the response [s] (None: the last sample).
        window: Final window [s] of the steady value.

    Returns:
        Initial and steady value, rise time and overshoot."""
    end = float(t[-1]) if t_end is None else t_end
    i0 = int(np.searchsorted(t, t_step))
    initial = float(y[max(i0 - 1, 0)])
    steady = steady_mean(t, y, end, window)
    change = steady - initial
    if abs(change) < 1e-12:
        return StepResponse(initial, steady, None, None)
    inside = t <= end
    normalised = (y[inside] - initial) / change
    t_in = t[inside]
    t10 = first_crossing(t_in, normalised, 0.1, i0)
    t90 = first_crossing(t_in, normalised, 0.9, i0)
    rise = None if t10 is None or t90 is None else t90 - t10
    overshoot = max(float(np.max(normalised[i0:])) - 1.0, 0.0) * 100.0
    return StepResponse(initial, steady, rise, overshoot)
