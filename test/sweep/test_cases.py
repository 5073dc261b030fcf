from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from sweep.conftest import write_spec
from vehicle_sim.errors import ScenarioError
from vehicle_sim.scenario import load_scenario
from vehicle_sim.sweep.cases import build, case_data
from vehicle_sim.sweep.spec import Base, load_spec

BASE = Base(
    {
        'name': 'b',
        'duration': 2.0,
        'parameters': {'chassis': {'izz': 1500.0}},
        'initial': {'u': 20.0},
        'events': [{'channel': 'steering_angle', 'type': 'step', 'time': 1.0, 'value': 0.02}],
    },
    'b.yaml',
)


def test_each_kind_of_key_is_set_in_the_scenario_mapping() -> None:
    overrides = (
        ('chassis.mass', 1234.0),
        ('initial.v', 0.5),
        ('duration', 3.0),
        ('events.0.value', 0.03),
    )
    data = case_data(BASE, overrides)
    assert data['parameters'] == {'chassis.izz': 1500.0, 'chassis.mass': 1234.0}
    assert data['initial'] == {'u': 20.0, 'v': 0.5}
    assert data['duration'] == 3.0
    assert data['events'][0]['value'] == 0.03
    assert BASE.data['events'][0]['value'] == 0.02  # the base is left as it was


def test_the_sweeps_vehicle_replaces_the_scenarios() -> None:
    data = case_data(Base(BASE.data, 'b.yaml', 'drag_race_car'), ())
    assert data['vehicle'] == 'drag_race_car'


def test_a_case_is_the_scenario_the_loader_makes_of_its_mapping(tmp_path: Path) -> None:
    spec = load_spec(write_spec(tmp_path, {'grid': {'chassis.mass': [1400.0]}}))
    built = build(spec.base, spec.cases()[0])
    written = tmp_path / 'case.yaml'
    written.write_text(yaml.safe_dump(built.data))
    loaded = load_scenario(written)
    assert built.scenario.parameters == loaded.parameters == {'chassis.mass': 1400.0}
    assert built.vehicle == loaded.load_vehicle()
    assert built.vehicle.chassis.mass == 1400.0


def test_a_bad_value_gives_the_loaders_own_error(tmp_path: Path) -> None:
    spec = load_spec(write_spec(tmp_path, {'grid': {'chassis.mass': [-5.0]}}))
    with pytest.raises(ScenarioError) as err:
        build(spec.base, spec.cases()[0])
    data = yaml.safe_load((tmp_path / 'short.yaml').read_text())
    data['parameters'] = {'chassis.mass': -5.0}
    (tmp_path / 'short.yaml').write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError) as direct:
        load_scenario(tmp_path / 'short.yaml')
    assert str(err.value) == str(direct.value)
    assert 'chassis.mass = -5.0' in str(err.value)
