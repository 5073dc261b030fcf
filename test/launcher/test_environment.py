"""The launcher's own domain pick: a domain in which no DDS participant runs on this host."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from nodes.graph_helpers import Probe, fresh_domain_id

from vehicle_sim.launcher.environment import (
    DOMAINS,
    domain_in_use,
    free_domain,
    participant_port,
    ros_environment,
)


@pytest.fixture
def occupied() -> Iterator[int]:
    """A domain of this test session's range with one participant (a probe node) in it."""
    domain = fresh_domain_id()
    probe = Probe('test_domain_probe', domain)
    try:
        yield domain
    finally:
        probe.close()


def test_port_formula_is_fast_dds_participant_0s_discovery_port() -> None:
    assert participant_port(0, 0) == 7410
    assert participant_port(1, 0) == 7660
    assert participant_port(140, 1) == 42412


@pytest.mark.graph
def test_a_domain_with_a_participant_is_in_use(occupied: int) -> None:
    assert domain_in_use(occupied)


@pytest.mark.graph
def test_free_domain_skips_the_domain_in_use(occupied: int) -> None:
    empty = fresh_domain_id()
    assert empty != occupied and not domain_in_use(empty)
    assert free_domain([occupied, empty]) == empty
    assert free_domain([empty, occupied]) == empty


def test_launcher_environment_gets_a_domain_without_participants() -> None:
    env = ros_environment(base={})
    domain = int(env['ROS_DOMAIN_ID'])
    assert domain in DOMAINS and not domain_in_use(domain)


@pytest.mark.graph
def test_a_domain_the_user_set_is_kept(occupied: int) -> None:
    assert ros_environment(base={'ROS_DOMAIN_ID': str(occupied)})['ROS_DOMAIN_ID'] == str(occupied)
