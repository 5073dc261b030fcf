"""What the studies read off an in-process run: time to a distance, the steady yaw rate.

Pure (no ROS): the runs come from the in-process runner (:mod:`vehicle_sim.runner`). Times in s,
distances in m (odom-frame x), yaw rates in rad/s.
"""

from __future__ import annotations

from collections.abc import Callable

from ..analysis import metrics, step_response
from ..analysis.timeseries import TimeSeries
from ..runner import SimResult

Simulate = Callable[[str], SimResult]


def time_to_distance(result: SimResult, distance: float = 100.0) -> float | None:
    """First time [s] the run's x - x[0] reaches ``distance`` [m], interpolated; None if never."""
    ts = TimeSeries({name: result.column(name) for name in ('t', 'x')}, result.scenario.name)
    return metrics.time_to_distance(ts, distance)


def steady_state_yaw_rate(result: SimResult, window_s: float = 1.0) -> float:
    """Mean yaw rate r [rad/s] over the last ``window_s`` [s] of the run."""
    t = result.column('t')
    return step_response.steady_mean(t, result.column('r'), float(t[-1]), window_s)
