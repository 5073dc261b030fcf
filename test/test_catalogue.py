"""The shipped scenarios' listing (``vehicle_sim/catalogue.py``): the listed fields as the full
load reads and checks them."""

from __future__ import annotations

from pathlib import Path

import pytest

from vehicle_sim import catalogue
from vehicle_sim.errors import ScenarioError
from vehicle_sim.scenario import load_scenario


def test_each_entry_is_the_fully_loaded_scenario_s() -> None:
    entries = catalogue.scenario_entries()
    assert [e.name for e in entries] == catalogue.scenario_names() != []
    for entry in entries:
        full = load_scenario(entry.name)
        assert (entry.duration, entry.description) == (full.duration, full.description)


@pytest.mark.parametrize(
    'text',
    [
        'duration: -1.0\n',  # out of range
        'description: [a]\nduration: 1.0\n',  # not a string
        'duration: 1.0\nspeed: 3\n',  # not a field of a scenario
        '- duration: 1.0\n',  # not a mapping
    ],
)
def test_a_bad_listed_field_is_refused_as_the_full_load_refuses_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, text: str
) -> None:
    (tmp_path / 'bad.yaml').write_text(text)
    monkeypatch.setattr(catalogue, 'shipped_scenario_dir', lambda: tmp_path)
    with pytest.raises(ScenarioError) as listed:
        catalogue.scenario_entries()
    with pytest.raises(ScenarioError) as loaded:
        load_scenario(tmp_path / 'bad.yaml', check_vehicle=False)
    assert str(listed.value) == str(loaded.value)
    assert str(tmp_path / 'bad.yaml') in str(listed.value)
