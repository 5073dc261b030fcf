from __future__ import annotations

import pytest

from vehicle_sim import ros_names


@pytest.mark.parametrize('name', ['chassis', '_x', 'a1_b', 'x' * 220])
def test_node_names_by_ros_rules(name: str) -> None:
    assert ros_names.is_node_name(name)


@pytest.mark.parametrize('name', ['', '9lives', 'bad name!', 'ñandú', 'a-b', 'x' * 221, None])
def test_names_ros_refuses(name: object) -> None:
    assert not ros_names.is_node_name(name)
