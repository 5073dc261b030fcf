"""A torque step's onset and the window means around it."""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_sim.analysis import torque_events
from vehicle_sim.analysis.timeseries import TimeSeries, synthetic


def _ramp() -> TimeSeries:
    t = np.arange(0.0, 2.0005, 0.001)
    torque = np.where(t >= 0.5, 3000.0, 0.0)
    return TimeSeries({'t': t, 'y': 2.0 * t, 'drive_torque': torque, 'brake_torque': 0 * t})


def test_window_mean_is_the_mean_over_the_half_open_window() -> None:
    # y = 2 t over (0.5, 1.0]: samples 0.501 .. 1.000, mean 2 * 0.7505.
    assert torque_events.window_mean(_ramp(), 'y', 0.5, 1.0) == pytest.approx(1.501, rel=1e-12)
    # An empty window (no sample in (1.0002, 1.0004]) gives the sample nearest its end, t = 1.
    assert torque_events.window_mean(_ramp(), 'y', 1.0002, 1.0004) == pytest.approx(2.0)


def test_torque_event_onset_and_value() -> None:
    event = torque_events.torque_event(_ramp(), 'drive_torque')
    assert event == torque_events.TorqueEvent('drive_torque', pytest.approx(0.5), 3000.0)
    assert torque_events.torque_event(_ramp(), 'brake_torque') is None
    assert torque_events.torque_event(_ramp(), 'no_such_channel') is None


def test_neutral_ratio_of_the_synthetic_step() -> None:
    # synthetic: r settles at 5 * 0.02 = 0.1 rad/s, u = 20 m/s, L = 3 m: u delta / L = 0.1333.
    ts = synthetic(duration=6.0)
    ratio = torque_events.neutral_ratio(ts, 5.0, 6.0, 3.0)
    assert ratio == pytest.approx(0.1 / (20.0 * 0.02 / 3.0), rel=1e-6)
    assert torque_events.neutral_ratio(ts, 0.0, 0.5, 3.0) is None  # no steer yet
