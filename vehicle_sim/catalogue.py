"""The shipped scenarios and vehicle presets by name, and what ``vehicle-sim scenarios`` lists of
each scenario (its duration and description), read from its file without building it: no numpy,
no vehicle, events or controllers (start-up: the listing answers in about a tenth of a second,
the full load of every scenario took 0.3-0.45 s). The top-level fields of a scenario file and
the checks of the listed ones are here, :func:`vehicle_sim.scenario.parse_scenario` uses them.
"""

from __future__ import annotations

from collections.abc import Mapping
from importlib import resources
from importlib.util import find_spec
from pathlib import Path
from typing import Any, NamedTuple

from .errors import ScenarioError
from .events import Fields
from .yaml_file import read_yaml

TOP_FIELDS = (
    ('name', 'description', 'duration', 'dt', 'vehicle', 'parameters', 'initial', 'events')
    + ('controllers', 'control_period', 'control_delay')
)  # fmt: skip
"""The fields of a scenario file's top level."""
MAX_DURATION_S = 3600.0  # [s] of sim time, the longest run a scenario may ask for


class ScenarioEntry(NamedTuple):
    """A shipped scenario as listed: its name, duration [s] and description."""

    name: str
    duration: float
    description: str


def shipped_scenario_dir() -> Path:
    """The shipped scenario files: data of the ``scenario_player`` package.

    Found by location, not by import: ``scenario_player`` (the player node) depends on this
    package, never the reverse.
    """
    spec = find_spec('scenario_player')
    if spec is None or not spec.submodule_search_locations:
        raise ScenarioError('the scenario_player package (the shipped scenarios) is not installed')
    return Path(next(iter(spec.submodule_search_locations))) / 'scenarios'


def scenario_names() -> list[str]:
    """Names of the shipped scenarios, sorted."""
    return sorted(p.stem for p in shipped_scenario_dir().glob('*.yaml'))


def preset_folder() -> Path:
    """The shipped vehicle presets' folder (``vehicle_sim/presets``)."""
    return Path(str(resources.files('vehicle_sim') / 'presets'))


def preset_names() -> list[str]:
    """Names of the shipped vehicle presets."""
    return sorted(p.name[:-5] for p in preset_folder().iterdir() if p.name.endswith('.yaml'))


def top_fields(data: Any, source: str) -> Fields:
    """The top level of a scenario file's document (``source`` names the file in messages).

    Raises:
        ScenarioError: Not a mapping, or a field not among :data:`TOP_FIELDS`."""
    if not isinstance(data, Mapping):
        raise ScenarioError(f'{source}: a scenario must be a YAML mapping')
    return Fields(data, source, TOP_FIELDS)


def duration_of(top: Fields) -> float:
    """The scenario's ``duration`` [s]: required, in (0, :data:`MAX_DURATION_S`]."""
    return top.number('duration', low=0.0, high=MAX_DURATION_S, low_open=True)


def description_of(top: Fields) -> str:
    """The scenario's ``description`` (empty if absent)."""
    return top.text('description', '')


def scenario_entries() -> list[ScenarioEntry]:
    """Every shipped scenario's name, duration and description, checked as a full load checks
    them, its other fields unread.

    Raises:
        ScenarioError: A file cannot be read, or one of those fields is invalid."""
    out = []
    for name in scenario_names():
        path = shipped_scenario_dir() / f'{name}.yaml'
        top = top_fields(read_yaml(path, ScenarioError, 'scenario'), str(path))
        out.append(ScenarioEntry(name, duration_of(top), description_of(top)))
    return out
