"""The vehicle the nodes build from a preset or params file."""

from __future__ import annotations

from pathlib import Path

import yaml

from vehicle_sim.params import load_vehicle, resolve_preset
from vehicle_sim.vehicle import node_vehicle


def test_a_vehicle_file_is_taken_as_the_nodes_load_it(tmp_path: Path) -> None:
    """A preset's installed copy names only some parameters (the nodes' defaults give the
    rest); a file extending a preset takes the preset's values for what it leaves out."""
    copy = tmp_path / 'ex4_car.yaml'
    copy.write_text(resolve_preset('ex4_car').read_text())
    assert node_vehicle(str(copy)) == load_vehicle('ex4_car')
    mine = tmp_path / 'mine.yaml'
    mine.write_text(
        yaml.safe_dump({'/**': {'ros__parameters': {'extends': 'ex4_car', 'chassis.a': 1.4}}})
    )
    assert node_vehicle(str(mine)) == load_vehicle('ex4_car', {'chassis.a': 1.4})
