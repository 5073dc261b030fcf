from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sweep.conftest import write_spec
from vehicle_sim.errors import ParameterError, ScenarioError
from vehicle_sim.sweep.spec import load_spec, resolve_spec, shipped_spec_dir


def test_the_cases_are_the_grids_product_in_the_files_order(tmp_path: Path) -> None:
    grid = {'chassis.mass': [1100.0, 1300.0, 1500.0], 'front_tyre.brush.mu': [0.8, 1.0]}
    spec = load_spec(write_spec(tmp_path, {'grid': grid}))
    cases = spec.cases()
    expected = list(itertools.product(*grid.values()))
    assert [c.case_id for c in cases] == list(range(6))
    assert [tuple(v for _, v in c.overrides) for c in cases] == expected
    assert spec.keys == ('chassis.mass', 'front_tyre.brush.mu')


def test_samples_are_the_seeded_draws_inside_each_grid_case(tmp_path: Path) -> None:
    body = {
        'grid': {'chassis.mass': [1100.0, 1300.0]},
        'samples': {
            'n': 3,
            'seed': 7,
            'initial.u': {'uniform': [15.0, 25.0]},
            'events.0.value': {'normal': [0.02, 0.002]},
        },
    }
    cases = load_spec(write_spec(tmp_path, body)).cases()
    rng = np.random.default_rng(7)
    u, steer = rng.uniform(15.0, 25.0, 3), rng.normal(0.02, 0.002, 3)
    assert len(cases) == 6
    for case in cases:
        values = dict(case.overrides)
        i = case.case_id % 3
        assert values['chassis.mass'] == [1100.0, 1300.0][case.case_id // 3]
        assert (values['initial.u'], values['events.0.value']) == (u[i], steer[i])


def test_a_cases_key_follows_its_values_and_the_base(tmp_path: Path) -> None:
    one = load_spec(write_spec(tmp_path, {'grid': {'chassis.mass': [1100.0, 1300.0]}})).cases()
    again = load_spec(write_spec(tmp_path, {'grid': {'chassis.mass': [1100.0, 1400.0]}})).cases()
    other = load_spec(
        write_spec(tmp_path, {'grid': {'chassis.mass': [1100.0]}, 'vehicle': 'drag_race_car'})
    ).cases()
    assert one[0].key == again[0].key
    assert one[1].key != again[1].key
    assert other[0].key != one[0].key


@pytest.mark.parametrize(
    ('body', 'named'),
    [
        ({'grid': {'chassis.mas': [1.0]}}, ["'chassis.mas'", "did you mean 'chassis.mass'"]),
        ({'grid': {'chassis.mass': []}}, ['grid.chassis.mass', '[]', 'non-empty list']),
        ({'grid': {'chassis.mass': 1000.0}}, ['grid.chassis.mass', '1000.0']),
        ({'grid': {'chassis.mass': [1000.0, 'heavy']}}, ['grid.chassis.mass', 'one kind']),
        ({'grid': {'chassis.mass': [float('nan')]}}, ['grid.chassis.mass', 'finite']),
        ({'grid': {'events.5.value': [0.01]}}, ["'events.5.value'", 'events.<index>.<field>']),
        ({'grid': {'events.0.type': ['ramp']}}, ["'events.0.type'"]),
        (
            {'samples': {'n': 2, 'initial.u': {'uniform': [25.0, 15.0]}}},
            ['samples.initial.u', "{'uniform': [25.0, 15.0]}", 'lo < hi'],
        ),
        (
            {'samples': {'n': 2, 'initial.u': {'normal': [20.0, 0.0]}}},
            ['samples.initial.u', 'sd > 0'],
        ),
        ({'samples': {'n': 2, 'initial.u': {'poisson': [2.0]}}}, ["{'poisson': [2.0]}"]),
        ({'samples': {'n': 0, 'initial.u': {'uniform': [1.0, 2.0]}}}, ['samples.n = 0', '>= 1']),
        ({'samples': {'n': 2, 'seed': -1}}, ['samples.seed = -1']),
        (
            {'grid': {'initial.u': [10.0]}, 'samples': {'n': 1, 'initial.u': {'uniform': [1, 2]}}},
            ["'initial.u' is both in grid and in samples"],
        ),
        ({'grid': {'duration': [1.0]}, 'sweeps': 2}, ["unknown key 'sweeps'", 'allowed: ']),
        ({}, ['nothing is swept']),
        ({'grid': {'chassis.mass': list(range(1, 400))} | {'duration': list(range(1, 300))}},
         ['119301 cases', 'at most 100000']),
    ],
)  # fmt: skip
def test_a_bad_sweep_file_is_refused_naming_the_key_and_value(
    tmp_path: Path, body: dict[str, Any], named: list[str]
) -> None:
    with pytest.raises(ParameterError) as err:
        load_spec(write_spec(tmp_path, body))
    assert str(tmp_path / 'spec.yaml') in str(err.value)
    for text in named:
        assert text in str(err.value)


def test_a_missing_scenario_is_the_scenarios_error(tmp_path: Path) -> None:
    path = tmp_path / 'spec.yaml'
    path.write_text('scenario: no_such_scenario\ngrid: {duration: [1.0]}\n')
    with pytest.raises(ScenarioError, match="scenario 'no_such_scenario' not found"):
        load_spec(path)


def test_the_shipped_example_loads_by_name() -> None:
    assert resolve_spec('ex4_mass_mu') == shipped_spec_dir() / 'ex4_mass_mu.yaml'
    spec = load_spec('ex4_mass_mu')
    assert len(spec.cases()) == 3 * 2 * 4
    with pytest.raises(ParameterError, match='one of: ex4_mass_mu'):
        resolve_spec('no_such_sweep')
