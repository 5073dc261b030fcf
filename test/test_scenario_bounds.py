"""Scenario loading's bounds and costs: events, memory, huge numbers, nested parameters, exact
command sums, and messages that show a value's start, never a structure whole."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from vehicle_sim.cli.main import main
from vehicle_sim.errors import ScenarioError
from vehicle_sim.scenario import parse_scenario


def base(**fields: Any) -> dict[str, Any]:
    return {'name': 'bounds', 'duration': 2.0, 'dt': 1e-3, 'initial': {'u': 20.0}, **fields}


def step(channel: str, time: float, value: float) -> dict[str, Any]:
    return {'channel': channel, 'type': 'step', 'time': time, 'value': value}


def simulate(tmp_path: Path, capsys: pytest.CaptureFixture[str], data: Any) -> str:
    """The error line of ``simulate`` of ``data`` as a scenario file (exit 2, no traceback)."""
    path = tmp_path / 'bounds.yaml'
    path.write_text(yaml.safe_dump(data))
    assert main(['simulate', str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f'error: {path}') and 'Traceback' not in err
    return err


# -- messages show a value cut, never a structure whole -------------------------------------


def test_a_structure_is_never_shown_whole() -> None:
    shared: Any = [1] * 9
    for _ in range(5):
        shared = [shared] * 9  # 9^6 = 531441 elements, as YAML aliases make them
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base(initial=shared), 'bounds.yaml')
    message = str(info.value)
    assert message.startswith('bounds.yaml.initial = [[[[') and len(message) < 200
