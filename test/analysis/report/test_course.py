"""The course's case lists and what the report takes from each case's vehicle."""

from __future__ import annotations

import dataclasses

import pytest

from scenario_player.scenario import load_scenario
from vehicle_sim.analysis.report import course
from vehicle_sim.errors import ParameterError


def test_only_filters_default_lists() -> None:
    names, skipped = course.select_cases('exercise', None)
    assert set(names) | set(skipped) == set(course.CASES['exercise'])
    assert 'ex4_rwd_3000' in names


def test_case_info_is_the_ex4_cars_preset() -> None:
    info = course.case_info(load_scenario('ex4_braking'))
    # ex4_car.yaml: a = b = 1.5 m, brush mu 1.2, radius 0.3 m, brake bias 0.75.
    assert (info.wheelbase, info.mu, info.radius_front, info.radius_rear) == (3.0, 1.2, 0.3, 0.3)
    assert info.brake_bias_front == 0.75


def test_unknown_tyre_model_is_a_parameter_error(monkeypatch: pytest.MonkeyPatch) -> None:
    scenario = load_scenario('ex4_braking')
    vehicle = scenario.load_vehicle()
    # A model a newer params.py may accept but the report does not know.
    axle = dataclasses.replace(vehicle.front_tyre)
    object.__setattr__(axle, 'model', 'pacejka_2002')
    odd = dataclasses.replace(vehicle, front_tyre=axle)
    monkeypatch.setattr(type(scenario), 'load_vehicle', lambda self, ref=None: odd)
    with pytest.raises(ParameterError, match=r"front_tyre.model = 'pacejka_2002': the report"):
        course.case_info(scenario)
