"""Run info (scenario file and resolved vehicle) of bags and CSVs: storage and reading."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader

from vehicle_sim import run_info
from vehicle_sim.bag import metadata
from vehicle_sim.bag.writer import BagWriter
from vehicle_sim.params import param_specs
from vehicle_sim.run_info import RunInfo
from vehicle_sim.scenario import load_scenario


@pytest.fixture(scope='module')
def braking() -> RunInfo:
    scenario = load_scenario('ex4_braking')
    return RunInfo.of(scenario, scenario.load_vehicle())


def test_of_a_scenario_holds_its_file_and_every_vehicle_parameter(braking: RunInfo) -> None:
    scenario = load_scenario('ex4_braking')
    assert braking.scenario == 'ex4_braking'
    assert braking.scenario_yaml == Path(scenario.source).read_text()
    assert list(braking.vehicle) == [spec.name for spec in param_specs()]
    assert braking.vehicle['chassis.brake_bias_front'] == 0.75
    assert braking.params() == scenario.load_vehicle()


def test_strings_read_back_equal(braking: RunInfo) -> None:
    strings = braking.strings()
    assert set(strings) == set(run_info.KEYS)
    assert all(isinstance(v, str) for v in strings.values())
    assert RunInfo.from_strings(strings, 'x') == braking


def test_sidecar_reads_back_equal(braking: RunInfo, tmp_path: Path) -> None:
    path = braking.write_sidecar(tmp_path / 'run.csv')
    assert path == tmp_path / 'run.run.yaml'
    assert run_info.of_run(tmp_path / 'run.csv') == braking
    assert yaml.safe_load(path.read_text())['vehicle']['chassis.mass'] == 1500.0


def test_a_run_without_info_reads_as_none(tmp_path: Path) -> None:
    (tmp_path / 'run.csv').write_text('t\n0\n')
    assert run_info.of_run(tmp_path / 'run.csv') is None
    assert RunInfo.from_strings({metadata.GAPS_KEY: '{}'}, 'x') is None


def test_the_mcap_record_is_read_when_metadata_yaml_lacks_it(
    braking: RunInfo, tmp_path: Path
) -> None:
    """Written at the start of every split file (before any message); a bag whose
    metadata.yaml was rebuilt without custom_data still has it."""
    bag = tmp_path / 'bag'
    records = {run_info.RECORD: braking.strings()}
    with BagWriter(bag, max_bag_size=1, records=records, custom_data=braking.strings()) as w:
        w.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
        for k in range(3):
            w.write('/clock', k, bytes(8))
    assert len(w.files) == 3
    for path in w.files:
        with path.open('rb') as stream:
            found = [(m.name, m.metadata) for m in make_reader(stream).iter_metadata()]
        assert (run_info.RECORD, braking.strings()) in found
    assert run_info.of_bag(bag) == braking
    info = metadata.read(bag)
    info.custom_data = None
    metadata.write(bag, info)
    assert run_info.of_bag(bag) == braking
    assert run_info.of_bag(w.files[1]) == braking
