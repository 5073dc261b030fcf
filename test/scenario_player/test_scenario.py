"""Scenario files: every shipped scenario loads; invalid ones fail naming file, field and range."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml

from scenario_player.scenario import (
    CHANNELS,
    load_scenario,
    parse_scenario,
    resolve_scenario,
    scenario_names,
)
from vehicle_sim.errors import ScenarioError

DT = 1e-3


def base() -> dict[str, Any]:
    return {
        'name': 'broken',
        'duration': 2.0,
        'dt': DT,
        'vehicle': 'ex4_car',
        'initial': {'u': 20.0},
        'events': [{'channel': 'steering_angle', 'type': 'step', 'time': 1.0, 'value': 0.02}],
    }


def write(tmp_path: Path, data: Any) -> Path:
    path = tmp_path / 'broken.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def test_shipped_scenarios_exist() -> None:
    names = scenario_names()
    exercise = [n for n in names if n.startswith('ex4_')]
    assert sorted(exercise) == sorted(EX4_CASES)
    assert len([n for n in names if n.startswith('handling_')]) == 28
    assert len([n for n in names if n.startswith('drag_')]) == 6


EX4_CASES = [
    'ex4_step_steer_small',
    'ex4_step_steer_large',
    'ex4_braking',
    'ex4_rwd_1000',
    'ex4_rwd_3000',
    'ex4_fwd_1000',
    'ex4_fwd_3000',
]


@pytest.mark.parametrize('name', scenario_names())
def test_every_shipped_scenario_loads(name: str) -> None:
    scenario = load_scenario(name)
    assert scenario.name == name
    assert scenario.source.endswith(f'{name}.yaml')
    assert scenario.steps == round(scenario.duration / scenario.dt)
    scenario.load_vehicle()


@pytest.mark.parametrize('name', EX4_CASES)
def test_exercise_scenarios_use_the_exercise_setup(name: str) -> None:
    scenario = load_scenario(name)
    assert scenario.name == name
    assert scenario.source.endswith(f'{name}.yaml')
    assert scenario.duration == 10.0 and scenario.dt == DT
    assert scenario.steps == 10000
    assert scenario.initial_u == 20.0
    assert scenario.commands(0).steering_angle == 0.0
    vehicle = scenario.load_vehicle()
    assert vehicle.chassis.mass == 1500.0


def test_unknown_name_lists_the_shipped_ones() -> None:
    with pytest.raises(ScenarioError, match='ex4_nothing') as info:
        resolve_scenario('ex4_nothing')
    assert 'ex4_braking' in str(info.value)


def mutate(path: str, value: Any) -> dict[str, Any]:
    data = base()
    target = data
    keys = path.split('.')
    for key in keys[:-1]:
        target = target[int(key)] if isinstance(target, list) else target[key]
    target[keys[-1]] = value
    return data


# (mutated data, words the message must contain: field, value, what is allowed)
INVALID = {
    'unknown field': (
        {**base(), 'durration': 5.0},
        ['durration', 'allowed', 'duration', 'events'],
    ),
    'negative duration': (mutate('duration', -1.0), ['duration', '-1.0', '(0.0, 3600.0]']),
    'zero duration': (mutate('duration', 0), ['duration', '= 0', '(0.0, 3600.0]']),
    'duration not a number': (mutate('duration', 'ten'), ['duration', "'ten'", 'number']),
    'dt too large': (mutate('dt', 0.1), ['dt', '0.1', '[1e-05, 0.01]']),
    'dt too small': (mutate('dt', 1e-7), ['dt', '1e-07', '[1e-05, 0.01]']),
    'bad channel': (
        mutate('events.0.channel', 'throttle'),
        ['events[0].channel', "'throttle'", *CHANNELS],
    ),
    'bad event type': (
        mutate('events.0.type', 'jump'),
        ['events[0].type', "'jump'", 'step, ramp, sine, chirp'],
    ),
    'field of another event type': (
        mutate('events.0.start', 1.0),
        ['events[0]', "'start'", 'allowed', 'time'],
    ),
    'negative event time': (mutate('events.0.time', -1.0), ['events[0].time', '-1.0', '[0.0']),
    'ramp ends before it starts': (
        {
            **base(),
            'events': [
                {'channel': 'brake_torque', 'type': 'ramp', 'start': 2.0, 'end': 1.0, 'value': 1.0}
            ],
        },
        ['events[0].end', '1.0', '(2.0'],
    ),
    'event not a mapping': ({**base(), 'events': [5]}, ['events[0]', '5', 'mapping']),
    'events not a list': ({**base(), 'events': {'a': 1}}, ['events', "{'a': 1}", 'list']),
    'initial speed out of range': (mutate('initial.u', 500.0), ['initial.u', '500.0', '150.0]']),
    'unknown initial field': (mutate('initial.w', 1.0), ['initial', "'w'", 'u, v, r']),
    'bad vehicle parameter': (
        {**base(), 'parameters': {'chassis.mass': -5.0}},
        ['vehicle', 'chassis.mass', '-5.0', '> 0'],
    ),
    'unknown vehicle parameter': (
        {**base(), 'parameters': {'chassis.weight': 5.0}},
        ['vehicle', "'chassis.weight'", 'allowed', 'chassis.mass'],
    ),
}


@pytest.mark.parametrize('case', INVALID)
def test_invalid_scenario_names_file_field_value_and_range(tmp_path: Path, case: str) -> None:
    data, words = INVALID[case]
    path = write(tmp_path, data)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    message = str(info.value)
    assert str(path) in message
    for word in words:
        assert word in message, f'{word!r} missing from {message!r}'


@pytest.mark.parametrize('document', ['[1, 2]', '42', '', 'just text'])
def test_non_mapping_scenario(tmp_path: Path, document: str) -> None:
    path = tmp_path / 'list.yaml'
    path.write_text(document)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(path) in str(info.value)
    assert 'mapping' in str(info.value)


def test_unparsable_yaml_chains_the_cause(tmp_path: Path) -> None:
    path = tmp_path / 'bad.yaml'
    path.write_text('duration: [1.0\n')
    with pytest.raises(ScenarioError, match='cannot read') as info:
        load_scenario(path)
    assert isinstance(info.value.__cause__, yaml.YAMLError)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match='no such scenario file'):
        load_scenario(tmp_path / 'absent.yaml')


def events(*raw: dict[str, Any]):
    return parse_scenario({**base(), 'events': list(raw)}, 'inline.yaml')


def test_events_of_a_channel_add_up() -> None:
    s = events(
        {'channel': 'drive_torque', 'type': 'step', 'time': 0.5, 'value': 100.0},
        {'channel': 'drive_torque', 'type': 'ramp', 'start': 1.0, 'end': 1.5, 'value': 50.0},
        {'channel': 'brake_torque', 'type': 'step', 'time': 0.0, 'value': 7.0},
    )
    assert s.commands(499) == (0.0, 0.0, 7.0)
    assert s.commands(500) == (0.0, 100.0, 7.0)
    assert s.commands(1250) == (0.0, 125.0, 7.0)
    assert s.commands(1500) == (0.0, 150.0, 7.0)
    assert s.commands(2000) == (0.0, 150.0, 7.0)


def test_sine_and_chirp_events() -> None:
    s = events(
        {'channel': 'steering_angle', 'type': 'sine', 'start': 1.0, 'end': 1.5,
         'amplitude': 0.03, 'frequency': 2.0},
    )  # fmt: skip
    assert s.commands(999).steering_angle == 0.0
    assert s.commands(1125).steering_angle == pytest.approx(0.03, rel=1e-12)  # quarter period
    assert s.commands(1500).steering_angle == 0.0
    c = events(
        {'channel': 'steering_angle', 'type': 'chirp', 'start': 0.0, 'end': 1.0,
         'amplitude': 0.1, 'f0': 1.0, 'f1': 3.0},
    )  # fmt: skip
    # phase 2 pi (f0 tau + (f1 - f0) tau^2 / (2 T)): at tau = 0.25 s it is 2 pi * 0.3125.
    expected = 0.1 * math.sin(2.0 * math.pi * 0.3125)
    assert c.commands(250).steering_angle == pytest.approx(expected, rel=1e-12)


def test_relative_vehicle_file_is_resolved_next_to_the_scenario(tmp_path: Path) -> None:
    (tmp_path / 'car.yaml').write_text(
        yaml.safe_dump({'/**': {'ros__parameters': {'chassis': {'mass': 1234.0}}}})
    )
    path = write(tmp_path, {**base(), 'vehicle': 'car.yaml'})
    scenario = load_scenario(path)
    assert scenario.load_vehicle().chassis.mass == 1234.0
