"""Fixtures of the launcher's tests."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest
from nodes.graph_helpers import domain_range

from vehicle_sim.launcher import environment


@pytest.fixture
def picks_domain(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    """``ROS_DOMAIN_ID`` unset, so a run reserves a free domain: from this session's test range
    (not the launcher's), with lock files of this test's own and logs in ``tmp_path``; what it
    leaves reserved is given back after the test."""
    first, count = domain_range()
    pick = environment.free_domain
    monkeypatch.delenv('ROS_DOMAIN_ID', raising=False)
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'log'))
    monkeypatch.setattr(environment, 'RESERVATIONS', tmp_path / 'domains')
    monkeypatch.setattr(environment, 'free_domain', lambda: pick(range(first, first + count)))
    held = dict(environment._held)
    yield
    for domain in set(environment._held) - set(held):
        environment.release_domain(domain)
