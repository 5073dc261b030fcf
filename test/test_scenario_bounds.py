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

HUGE = 10**400  # a 401-digit integer: YAML reads it, float() overflows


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


# -- numbers too large for a float ------------------------------------------------------------

POLYLINE = {'type': 'path_follower', 'path': {'type': 'polyline', 'points': [[0, 0], [HUGE, 0]]}}
HUGE_FIELDS = {
    'duration': (base(duration=HUGE), ['.duration = 10000000', '...', '(0.0, 3600.0]']),
    'event value': (
        base(events=[step('drive_torque', 1.0, HUGE)]),
        ['.events[0].value = 10000000', '...', 'must be a number in [-inf, inf]'],
    ),
    'initial speed': (base(initial={'u': -HUGE}), ['.initial.u = -10000000', '150.0]']),
    'polyline point': (
        base(controllers=[POLYLINE]),
        ['.controllers[0].path.points = [[0, 0], [10000000', 'finite numbers'],
    ),
    'vehicle parameter': (
        base(parameters={'chassis.mass': HUGE}),
        ['chassis.mass = 10000000', '...', 'finite number, within +-1.79769e+308'],
    ),
}


@pytest.mark.parametrize('case', HUGE_FIELDS)
def test_a_400_digit_number_names_the_field_and_range(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    data, words = HUGE_FIELDS[case]
    err = simulate(tmp_path, capsys, data)
    assert len(err) < 400, err
    for word in words:
        assert word in err, f'{word!r} missing from {err!r}'


def test_a_structure_is_never_shown_whole() -> None:
    shared: Any = [1] * 9
    for _ in range(5):
        shared = [shared] * 9  # 9^6 = 531441 elements, as YAML aliases make them
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base(initial=shared), 'bounds.yaml')
    message = str(info.value)
    assert message.startswith('bounds.yaml.initial = [[[[') and len(message) < 200
