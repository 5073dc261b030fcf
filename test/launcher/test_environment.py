"""The launcher's own domain pick: a domain in which no DDS participant runs on this host."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from nodes.graph_helpers import Probe, fresh_domain_id

from vehicle_sim.errors import ParameterError
from vehicle_sim.graph.domain import DOMAIN_ID_MAX, TEST_DOMAINS
from vehicle_sim.launcher import environment
from vehicle_sim.launcher.environment import (
    DOMAINS,
    domain_in_use,
    free_domain,
    release_domain,
    ros_environment,
    run_environment,
)


@pytest.fixture(autouse=True)
def reservations(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A lock folder of this test's own, and every domain this test reserved given back."""
    folder = tmp_path / 'domains'
    monkeypatch.setattr(environment, 'RESERVATIONS', folder)
    yield folder
    for domain in list(environment._held):
        release_domain(domain)


@pytest.fixture
def occupied() -> Iterator[int]:
    """A domain of this test session's range with one participant (a probe node) in it."""
    domain = fresh_domain_id()
    probe = Probe('test_domain_probe', domain)
    try:
        yield domain
    finally:
        probe.close()


@pytest.mark.graph
def test_a_domain_with_a_participant_is_in_use(occupied: int) -> None:
    assert domain_in_use(occupied)


@pytest.mark.graph
def test_free_domain_skips_the_domain_in_use(occupied: int) -> None:
    empty = fresh_domain_id()
    assert empty != occupied and not domain_in_use(empty)
    assert free_domain([occupied, empty]) == empty
    release_domain(empty)
    assert free_domain([empty, occupied]) == empty


@pytest.mark.parametrize('base', [{}, {'ROS_DOMAIN_ID': ''}])
def test_launcher_environment_gets_a_domain_without_participants(base: dict[str, str]) -> None:
    """Unset or empty (rcl: the default domain, 0, the same as unset): a free domain."""
    env = ros_environment(base=base)
    domain = int(env['ROS_DOMAIN_ID'])
    assert domain in DOMAINS and not domain_in_use(domain)


@pytest.mark.parametrize('value', ['234', 'abc', '-1', '010'])
def test_an_invalid_domain_is_refused_naming_it(value: str) -> None:
    with pytest.raises(ParameterError, match=f'^ROS_DOMAIN_ID = {value!r}: must be an integer'):
        ros_environment(base={'ROS_DOMAIN_ID': value})


@pytest.mark.graph
def test_a_domain_the_user_set_is_kept(occupied: int) -> None:
    assert ros_environment(base={'ROS_DOMAIN_ID': str(occupied)})['ROS_DOMAIN_ID'] == str(occupied)


def test_launchers_starting_together_never_pick_one_domain(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Two picks from the same start (as two launchers whose search began at the same place),
    before either graph holds a DDS port: the first one's domain is reserved, so the second
    takes the next; given back, it is free again."""
    monkeypatch.setattr(environment.time, 'monotonic_ns', lambda: 0)
    domains = [fresh_domain_id(), fresh_domain_id()]
    first = free_domain(domains)
    second = free_domain(domains)
    assert {first, second} == set(domains)
    release_domain(first)
    assert free_domain(domains) == first


def test_a_reservation_ends_with_the_process_that_held_it(reservations: Path) -> None:
    """Another process's reservation is respected while it lives, and gone once it died (the
    kernel drops its lock: no stale file blocks a domain)."""
    held, other = fresh_domain_id(), fresh_domain_id()
    code = (
        'import sys\n'
        'from pathlib import Path\n'
        'from vehicle_sim.launcher import environment as e\n'
        f'e.RESERVATIONS = Path({str(reservations)!r})\n'
        f'print(e.free_domain([{held}]), flush=True)\n'
        'sys.stdin.read()\n'
    )
    with subprocess.Popen(
        [sys.executable, '-c', code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    ) as child:
        assert child.stdout is not None and child.stdin is not None
        assert child.stdout.readline().strip() == str(held)
        assert free_domain([held, other]) == other
        child.stdin.close()
        assert child.wait(timeout=30) == 0
    assert free_domain([held]) == held


def test_the_launchers_range_is_outside_the_test_suites_default() -> None:
    """A user's run and a test session on one machine don't reach for the same domains."""
    assert not set(DOMAINS) & set(TEST_DOMAINS)
    assert max(DOMAINS) == DOMAIN_ID_MAX


GRAPHS_TOGETHER = 4


@pytest.mark.graph
def test_graphs_started_together_each_get_a_domain_of_their_own(tmp_path: Path) -> None:
    """``vehicle-sim run`` started four times at once with ``ROS_DOMAIN_ID`` unset: each picks
    a domain of its own (no chassis refuses another's), and every run completes."""
    scenario = tmp_path / 'short.yaml'
    scenario.write_text(
        'name: short\ndescription: short\nduration: 0.2\ndt: 0.001\nvehicle: ex4_car\n'
        'initial: {u: 20.0, v: 0.0, r: 0.0}\nevents: []\n'
    )
    env = {k: v for k, v in os.environ.items() if k != 'ROS_DOMAIN_ID'}
    argv = [sys.executable, '-m', 'vehicle_sim.cli.main', 'run', str(scenario), '--no-bag']
    runs = [
        subprocess.Popen(
            [*argv, '--quiet'],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for _ in range(GRAPHS_TOGETHER)
    ]
    outputs = [run.communicate(timeout=120)[0] for run in runs]
    assert [run.returncode for run in runs] == [0] * GRAPHS_TOGETHER, outputs
    domains = [re.search(r'ROS_DOMAIN_ID=(\d+)', out) for out in outputs]
    picked = [int(m.group(1)) for m in domains if m]
    assert len(picked) == GRAPHS_TOGETHER, outputs
    assert len(set(picked)) == GRAPHS_TOGETHER and set(picked) <= set(DOMAINS)


@pytest.mark.usefixtures('picks_domain')
def test_a_run_environment_gives_back_the_domain_it_reserved() -> None:
    before = dict(environment._held)
    with run_environment() as env:
        domain = int(env['ROS_DOMAIN_ID'])
        assert domain in environment._held and domain not in before
    assert environment._held == before
    with pytest.raises(KeyboardInterrupt), run_environment() as env:  # a run stopped
        assert int(env['ROS_DOMAIN_ID']) in environment._held
        raise KeyboardInterrupt
    assert environment._held == before


@pytest.mark.usefixtures('picks_domain')
def test_a_run_environment_keeps_what_it_did_not_reserve(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A domain the user set is left alone, even one this process holds for something else."""
    held = environment.free_domain()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(held))
    with run_environment() as env:
        assert env['ROS_DOMAIN_ID'] == str(held)
    assert held in environment._held
