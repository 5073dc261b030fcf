"""Controllers in a run: limit checks of answers, the shipped manoeuvres in closed loop."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
import yaml

from vehicle_sim.control.interface import ControlOutput
from vehicle_sim.errors import SimulationError
from vehicle_sim.manoeuvres.lane_change import scenario_track_path, track_lane_change
from vehicle_sim.runner import SimResult, run, simulate
from vehicle_sim.scenario import load_scenario, parse_scenario, resolve_scenario

from .conftest import Recorder, scenario

DLC = 'iso3888_double_lane_change'
WIDTH = 1.8  # [m] the width the shipped DLC assumes for the exercise car


@pytest.mark.parametrize(
    ('answer', 'message'),
    [
        (ControlOutput(steering_angle=0.7), r'steering_angle = 0\.7: \|steer\| must be <= '),
        (ControlOutput(drive_torque=math.inf), r'drive_torque = inf: not a finite number'),
        (ControlOutput(brake_torque=-1.0), r'brake_torque = -1\.0: brake torque must be in'),
    ],
)
def test_an_answer_outside_the_limits_stops_the_run(answer: ControlOutput, message: str) -> None:
    bad_at_3 = Recorder(lambda n: answer if n == 3 else ControlOutput())
    with pytest.raises(SimulationError, match=r"controller 'recorder' answered tick 30 \(t = "):
        run(scenario(), controllers=[bad_at_3])
    with pytest.raises(SimulationError, match=message):
        run(scenario(), controllers=[bad_at_3])


def dlc_at(kmh: float) -> SimResult:
    """The shipped double lane change with its entry and target speed set to ``kmh``."""
    path = resolve_scenario(DLC)
    data: dict[str, Any] = yaml.safe_load(path.read_text())
    u = kmh / 3.6
    data['initial']['u'] = u
    data['controllers'][1]['target_speed'] = u
    data['duration'] = (30.0 + 61.0 + 20.0) / u
    return run(parse_scenario(data, str(path)))


def gate_clearance(res: SimResult) -> float:
    """Smallest distance [m] of the body (the wheelbase times the width) to a cone line."""
    p, path = res.vehicle.chassis, scenario_track_path(load_scenario(DLC))
    assert path is not None and dict(path.values)['vehicle_width'] == WIDTH
    return track_lane_change(res.columns, path, p.a, p.b).clearance


def test_the_exercise_car_follows_the_double_lane_change_within_the_cones_at_60_kmh() -> None:
    res = dlc_at(60.0)
    assert gate_clearance(res) > 0.05
    c = res.columns
    assert c['x'][-1] > 91.0  # through the whole track
    before = c['x'] < 30.0  # the speed controller holds the speed up to the throttle release
    assert np.max(np.abs(c['u'][before] - 60.0 / 3.6)) < 0.01
    # coasting from the tick after the first at x >= 30 m on: two periods of travel at most
    assert not np.any(c['drive_torque'][c['x'] > 30.0 + 2 * 0.01 * 60.0 / 3.6])
    assert np.max(np.abs(c['steering_angle'])) < 0.2  # far from the steer limit


def test_a_closed_loop_run_is_deterministic() -> None:
    first, second = simulate(DLC).data, simulate(DLC).data
    assert np.array_equal(first, second)
