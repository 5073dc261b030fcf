"""``vehicle-sim scenarios`` (``vehicle_sim/cli/scenarios.py``): every shipped scenario with the
duration and description it loads with, then the presets."""

from __future__ import annotations

import pytest

from vehicle_sim.cli.main import main
from vehicle_sim.params import preset_names
from vehicle_sim.scenario import load_scenario, scenario_names


def test_lists_each_scenario_as_fully_loaded_and_each_preset(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The listing reads the files without checking their vehicles (start-up time): the lines
    are those of the scenarios loaded and checked in full."""
    assert main(['scenarios']) == 0
    loaded = {name: load_scenario(name) for name in scenario_names()}
    expected = [
        'scenarios:',
        *(f'  {name:34s} {s.duration:6.1f} s  {s.description}' for name, s in loaded.items()),
        'vehicle presets:',
        *(f'  {name}' for name in preset_names()),
    ]
    assert capsys.readouterr().out.splitlines() == expected
