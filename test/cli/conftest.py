"""A short recorded graph run of handling vehicle 2 (L = 2.2 m), shared by the CLI tests."""

from __future__ import annotations

import contextlib
import io
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml
from nodes.graph_helpers import fresh_domain_id

from vehicle_sim.cli.main import main

STEER_RAD = 0.035
SPEED = 20.0  # [m/s], constant: the vehicle's chassis.constant_speed
WHEELBASE_M = 2.2  # handling_vehicle2: a + b = 1.05 + 1.15 m


@dataclass(frozen=True)
class RecordedRun:
    scenario: Path  # the scenario file
    bag: Path
    code: int
    err: str


@pytest.fixture(scope='session')
def handling_v2_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """1.2 s of handling_vehicle2 through the graph (``vehicle-sim run``), a steer step at
    0.1 s: the steady window of the metrics (the last 1 s) lies after it."""
    root = tmp_path_factory.mktemp('handling_v2')
    scenario = root / 'v2_step.yaml'
    scenario.write_text(
        yaml.safe_dump(
            {
                'name': 'v2_step',
                'duration': 1.2,
                'vehicle': 'handling_vehicle2',
                'initial': {'u': SPEED},
                'events': [
                    {'channel': 'steering_angle', 'type': 'step', 'time': 0.1, 'value': STEER_RAD}
                ],
            },
            sort_keys=False,
        )
    )
    bag = root / 'bag'
    err = io.StringIO()
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        mp.setenv('ROS_DOMAIN_ID', str(fresh_domain_id()))
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            code = main(['run', str(scenario), '--bag', str(bag), '--quiet'])
    return RecordedRun(scenario, bag, code, err.getvalue())
