"""Sweep files shared by the sweep tests: short step-steer runs (0.3 s, the steer at 0.1 s)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from vehicle_sim.scenario import resolve_scenario
from vehicle_sim.sweep.spec import SweepSpec, load_spec

SHORT_S = 0.3


def short_scenario(folder: Path) -> Path:
    """``folder/short.yaml``: ex4_step_steer_small for 0.3 s, the steer step at 0.1 s."""
    data = yaml.safe_load(resolve_scenario('ex4_step_steer_small').read_text())
    data.update(name='short', duration=SHORT_S)
    data['events'][0]['time'] = 0.1
    path = folder / 'short.yaml'
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def write_spec(folder: Path, body: dict[str, Any], name: str = 'spec.yaml') -> Path:
    """A sweep file of ``body`` over :func:`short_scenario` (unless ``body`` names one)."""
    scenario = short_scenario(folder)
    path = folder / name
    path.write_text(yaml.safe_dump({'scenario': scenario.name, **body}, sort_keys=False))
    return path


# Two good masses, one bad (a failed case: the scenario's normal error), one diverging
# (izz = 1e-6 kg m^2: the yaw equation explodes after the steer step).
MIXED_GRID = {'chassis.mass': [1200.0, 1400.0, -5.0], 'chassis.izz': [1500.0, 1.0e-6]}


@pytest.fixture
def mixed_spec(tmp_path: Path) -> SweepSpec:
    """A sweep of :data:`MIXED_GRID`: 6 cases, 4 of them failing."""
    return load_spec(write_spec(tmp_path, {'grid': MIXED_GRID}))
