"""``dlc-sweep`` on the sweep engine (vehicle_sim/sweep/dlc.py): on a cluster of two workers the
runs and the refined summary are the sequential study's, in its order."""

from __future__ import annotations

import pytest

from vehicle_sim.errors import ScenarioError
from vehicle_sim.studies import dlc_summary, dlc_sweep
from vehicle_sim.sweep import dlc

VEHICLES, SPEEDS, DRIVERS = ['handling_vehicle2'], [60.0, 65.0], ['pursuit', 'preview']


@pytest.mark.slow
def test_two_workers_give_the_sequential_runs_and_summary() -> None:
    """Pursuit passes 60 and fails 65 km/h: its bisection (one task) runs 62.5 km/h."""
    done = dlc.run_dlc_sweep(VEHICLES, SPEEDS, dlc_sweep.DLC_SCENARIO, DRIVERS, refine=2.5,
                             jobs=2)  # fmt: skip
    points = dlc_sweep.dlc_sweep(VEHICLES, SPEEDS, drivers=DRIVERS)
    assert done.points == points
    assert [(p.driver, p.speed_kmh) for p in points] == [(d, s) for d in DRIVERS for s in SPEEDS]
    rows = dlc_summary.summary(dlc_sweep.DLC_SCENARIO, points, VEHICLES, DRIVERS, refine=2.5)
    assert done.summary == rows
    assert [p.result.passed for p in points] == [True, False, True, True]
    pursuit = rows[0][5]
    assert pursuit in (60.0, 62.5)  # refined between the sweep's pass and fail
    assert pursuit == dlc_sweep.refined_passing_speed(
        dlc_sweep.load_scenario(dlc_sweep.DLC_SCENARIO), points, VEHICLES[0], 'pursuit', 2.5
    )


def test_a_scenario_without_a_lane_change_is_refused_before_a_cluster() -> None:
    with pytest.raises(ScenarioError, match=r'ex4_braking.yaml: no path follower on an'):
        dlc.run_dlc_sweep(VEHICLES, SPEEDS, 'ex4_braking', DRIVERS, refine=0.0, jobs=2)
