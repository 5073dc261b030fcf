from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any

import pytest
import yaml
from nodes.graph_helpers import domain_range

from sweep.conftest import write_spec
from vehicle_sim.launcher import environment
from vehicle_sim.sweep import graph_engine
from vehicle_sim.sweep.engines import FAILED, Block
from vehicle_sim.sweep.spec import load_spec


def test_each_graph_runs_in_a_domain_it_reserved_and_gives_back(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The plumbing without a graph: the run's command, environment and scenario file."""
    spec = load_spec(write_spec(tmp_path, {'grid': {'chassis.mass': [1250.0]}}))
    seen: dict[str, Any] = {}
    monkeypatch.setattr(environment, 'domain_in_use', lambda domain: False)

    def fake_run(command: list[str], **kwargs: Any) -> subprocess.CompletedProcess[str]:
        seen['command'], seen['env'] = command, kwargs['env']
        domain = int(kwargs['env']['ROS_DOMAIN_ID'])
        seen['held'] = domain in environment._held
        seen['scenario'] = yaml.safe_load(Path(command[4]).read_text())
        return subprocess.CompletedProcess(command, 2, '', 'warning: x\nerror: it broke\n')

    monkeypatch.setattr(subprocess, 'run', fake_run)
    first, count = domain_range()  # the session's own (VEHICLE_SIM_TEST_DOMAINS), not 185-186
    domains = (first + count - min(count, 2), first + count)
    block = Block('graph', spec.base, tuple(spec.cases()), domains)
    [r] = graph_engine.run_block(block)
    assert (r['status'], r['error']) == (FAILED, 'it broke')
    assert int(seen['env']['ROS_DOMAIN_ID']) in range(*domains)
    assert first <= int(seen['env']['ROS_DOMAIN_ID']) < first + count
    assert seen['env']['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    domain = int(seen['env']['ROS_DOMAIN_ID'])  # (another test's may be held still)
    assert seen['held'] and domain not in environment._held  # reserved while it ran, then not
    assert seen['command'][1:3] == ['-m', 'vehicle_sim.sweep.child']
    assert seen['scenario']['parameters'] == {'chassis.mass': 1250.0}


def test_a_run_without_an_error_line_names_its_exit_code() -> None:
    assert graph_engine._failure('Traceback\nboom\n', -9) == 'the graph run exited -9: boom'
