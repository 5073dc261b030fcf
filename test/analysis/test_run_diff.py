"""How two runs differ in their recorded scenario and vehicle."""

from __future__ import annotations

import pytest

from vehicle_sim.analysis import run_diff
from vehicle_sim.params import load_vehicle
from vehicle_sim.run_info import RunInfo
from vehicle_sim.scenario import load_scenario


@pytest.fixture(scope='module')
def braking() -> RunInfo:
    scenario = load_scenario('ex4_braking')
    return RunInfo.of(scenario, scenario.load_vehicle())


def test_equal_runs_have_no_differences(braking: RunInfo) -> None:
    assert run_diff.differences(braking, braking) == []
    assert run_diff.differences(None, None) == []


def test_differences_name_scenario_and_vehicle(braking: RunInfo) -> None:
    other = load_scenario('ex4_rwd_3000')
    rwd = RunInfo.of(other, load_vehicle('handling_vehicle2'))
    notes = run_diff.differences(braking, rwd)
    assert notes[0] == 'the runs differ in scenario: A ex4_braking, B ex4_rwd_3000'
    assert notes[1].startswith('the runs differ in vehicle: chassis.mass (A 1500.0, B 1150.0)')
    assert notes[1].endswith('parameters)')
    edited = RunInfo(braking.scenario, braking.scenario_yaml + '# a comment\n', braking.vehicle)
    assert run_diff.differences(braking, edited) == []  # the same data
    changed = RunInfo(
        braking.scenario, braking.scenario_yaml.replace('1500.0', '1600.0'), braking.vehicle
    )
    assert run_diff.differences(braking, changed) == [
        'the runs differ in scenario file: both ex4_braking, different content'
    ]


def test_a_run_without_info_beside_one_with_it_is_named(braking: RunInfo) -> None:
    assert run_diff.differences(braking, None) == [
        'B records no scenario or vehicle (an older bag or CSV): cannot tell whether the runs '
        'differ in them'
    ]
