"""The tyre-model registry: a model registered in one line is selectable by name everywhere."""

from __future__ import annotations

import re
from pathlib import Path

import docs_site
import pytest
import yaml

from vehicle_sim.errors import ParameterError
from vehicle_sim.params import AxleParams, VehicleParams, load_vehicle, param_specs, vehicle_params
from vehicle_sim.physics.chassis import Commands
from vehicle_sim.physics.step import initial_state, step
from vehicle_sim.physics.tyre_models import TYRE_MODELS, register
from vehicle_sim.physics.wheel import AxleInput

from .constant_tyre import NAME, ConstantParams, ConstantTyre, constant_model  # noqa: F401

SHIPPED = ('brush', 'magic_formula', 'linear')


def test_the_shipped_models_are_registered_in_order() -> None:
    # The order is the order of the parameter blocks in the params files the launcher writes.
    assert tuple(TYRE_MODELS) == SHIPPED


@pytest.mark.usefixtures('constant_model')
def test_a_registered_model_is_selectable_through_load_vehicle(
    tmp_path: Path,
) -> None:
    path = tmp_path / 'car.yaml'
    values = {'extends': 'ex4_car', 'front_tyre': {'model': NAME, NAME: {'stiffness': 1234.0}}}
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}))
    vehicle = load_vehicle(path)
    front = vehicle.front_tyre
    assert (front.model, front.tyre_params) == (NAME, ConstantParams(stiffness=1234.0))
    assert front.constant is front.tyre_params  # a block reads like an attribute
    assert vehicle.rear_tyre.model == 'brush'
    axle = front.build()
    assert isinstance(axle.tyre, ConstantTyre)
    f, _ = axle.step(AxleInput(20.0, -0.2, 4000.0, 0.0, 0.0, 0.0), 20.0 / 0.3, 0.001)
    assert f.fy == pytest.approx(1234.0 * 0.01, rel=1e-4)  # stiffness * atan(0.2 / 20)


@pytest.mark.usefixtures('constant_model')
def test_a_registered_model_has_its_parameters_and_runs_a_step() -> None:
    names = {spec.name for spec in param_specs()}
    assert {'front_tyre.constant.stiffness', 'rear_tyre.constant.radius'} <= names
    params = vehicle_params({'rear_tyre.model': NAME, 'rear_tyre.constant.stiffness': 9.0e4})
    assert params.rear_tyre.tyre_params == ConstantParams(stiffness=9.0e4)
    assert params.rear_tyre.peak_friction is None  # registered without a friction limit
    vehicle = VehicleParams(front_tyre=AxleParams(model=NAME)).build()
    state = initial_state(vehicle, 20.0)
    nxt, row = step(vehicle, state, Commands(0.02, 0.0, 0.0), 0.0, 0.001)
    assert nxt.chassis.r != 0.0  # the steered constant tyre turned the car


@pytest.mark.usefixtures('constant_model')
def test_an_unknown_model_names_the_registered_ones() -> None:
    with pytest.raises(ParameterError) as info:
        vehicle_params({'front_tyre.model': 'pacejka96'}, 'car.yaml')
    assert str(info.value) == (
        "car.yaml: front_tyre.model = 'pacejka96': must be one of "
        'brush, magic_formula, linear, constant'
    )


@pytest.mark.parametrize(
    ('name', 'problem'),
    [('brush', 'already registered'), ('Brush', 'must match'), ('tyres', 'taken by')],
)
def test_register_refuses_a_bad_name(name: str, problem: str) -> None:
    try:
        with pytest.raises(ValueError, match=problem):
            register(name, ConstantParams, ConstantTyre)
            AxleParams()  # a name of an AxleParams field is refused when the blocks are made
    finally:
        if name != 'brush':
            TYRE_MODELS.pop(name, None)


@pytest.mark.usefixtures('constant_model')
def test_the_documented_tables_list_every_registered_model_and_its_parameters() -> None:
    """The interface reference renders the registry: a model registered (here by a test) is in
    its tyre-model table, with its block's fields."""
    assert {'tyre-models', 'node-parameters'} <= set(docs_site.tables_on())
    listed = {model: fields.split(', ') for model, fields in docs_site.rendered('tyre-models')}
    assert list(listed) == [*SHIPPED, NAME] == list(TYRE_MODELS)
    for name, spec in TYRE_MODELS.items():
        assert listed[name] == [leaf.name for leaf in param_specs(spec.params())], name


def test_the_tyre_nodes_model_parameter_names_every_registered_model() -> None:
    rows = docs_site.rendered('node-parameters')
    (meaning,) = [row[3] for row in rows if row[:2] == ('tyre', 'model')]
    named = re.search(r'one of ([\w, ]+) \(', meaning)
    assert named, meaning
    assert named.group(1).split(', ') == list(TYRE_MODELS)
