"""One case's scenario: the swept values written into the scenario file's mapping, which is then
checked the normal way (:func:`vehicle_sim.scenario.parse_scenario`, its vehicle and commands
too), so a bad value gives the normal error text."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ..params import VehicleParams, flatten, param_specs
from ..run_info import RunInfo
from ..scenario import Scenario, parse_scenario
from .spec import Base, Case, Value


@dataclass(frozen=True)
class Built:
    """A case ready to run: its scenario, vehicle, and the mapping it was checked from (what a
    graph run writes to a file, and what its run record holds)."""

    scenario: Scenario
    vehicle: VehicleParams
    data: dict[str, Any]

    @property
    def run_info(self) -> RunInfo:
        """The run record of the case (as a recorded bag of it holds)."""
        text = yaml.safe_dump(self.data, sort_keys=False)
        flat = {spec.name: spec.default for spec in param_specs(self.vehicle)}
        return RunInfo(self.scenario.name, text, flat)


def case_data(base: Base, overrides: tuple[tuple[str, Value], ...]) -> dict[str, Any]:
    """The scenario mapping of a case: the base's with the sweep's vehicle and each value set."""
    data = copy.deepcopy(dict(base.data))
    if base.vehicle:
        data['vehicle'] = base.vehicle
    for key, value in overrides:
        _apply(data, key, value)
    return data


def _apply(data: dict[str, Any], key: str, value: Value) -> None:
    """Set one swept key in a scenario mapping (keys checked by :mod:`.spec`)."""
    if key == 'duration':
        data['duration'] = value
    elif key.startswith('initial.'):
        data['initial'] = {**(data.get('initial') or {}), key.partition('.')[2]: value}
    elif key.startswith('events.'):
        _, index, field = key.split('.', 2)
        events = list(data['events'])
        events[int(index)] = {**events[int(index)], field: value}
        data['events'] = events
    else:
        data['parameters'] = {**flatten(data.get('parameters') or {}), key: value}


def build(base: Base, case: Case) -> Built:
    """The case's checked scenario and vehicle.

    Raises:
        ScenarioError: A value makes the scenario or its vehicle invalid (the normal text).
        ParameterError: The sweep's vehicle file is invalid."""
    data = case_data(base, case.overrides)
    scenario = parse_scenario(data, base.source, Path(base.source).parent)
    vehicle = scenario.load_vehicle()
    data['vehicle'] = scenario.vehicle  # resolved: a copy of the file elsewhere finds it
    return Built(scenario, vehicle, data)
