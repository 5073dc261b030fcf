"""The ``graph`` engine: each case as its own node graph (as ``vehicle-sim run``, in a process
of its own, :mod:`.child`, recording a bag in a temporary folder), in a ROS domain this worker
reserved for it (:func:`vehicle_sim.launcher.environment.free_domain`: a lock file held while
the graph runs, so graphs started together never share a domain), discovery on loopback; the
metrics are read from the bag, as ``analyse`` reads it, and the folder is removed."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

from ..graph.domain import DOMAIN_ENV, RANGE_ENV
from ..launcher.environment import free_domain, release_domain
from . import cases, measure
from .engines import FAILED, OK, Block, ResultRow, error_text, row
from .spec import Case

ERROR_PREFIX = 'error: '


def run_block(block: Block) -> list[ResultRow]:
    """Each case of the block through its own graph."""
    out = []
    for case in block.cases:
        try:
            out.append(_run_case(block, case))
        except Exception as err:  # any failure of a case is its row
            out.append(row(case, FAILED, error_text(err)))
    return out


def _run_case(block: Block, case: Case) -> ResultRow:
    """One case: built, written to a file, run through the graph in a reserved domain."""
    built = cases.build(block.base, case)
    with tempfile.TemporaryDirectory(prefix='vehicle_sim-sweep-') as tmp:
        scenario = Path(tmp) / f'{built.scenario.name}.yaml'
        scenario.write_text(yaml.safe_dump(built.data, sort_keys=False))
        bag = Path(tmp) / 'bag'
        domain = free_domain(range(*block.domains))
        try:
            env = {**os.environ, DOMAIN_ENV: str(domain), RANGE_ENV: 'LOCALHOST'}
            command = [sys.executable, '-m', 'vehicle_sim.sweep.child', str(os.getpid())]
            command += [str(scenario), str(bag)]
            done = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
        finally:
            release_domain(domain)
        if done.returncode != 0:
            return row(case, FAILED, _failure(done.stderr, done.returncode))
        return row(case, OK, metrics=measure.of_bag(bag))


def _failure(stderr: str, code: int) -> str:
    """The run's ``error:`` line (its last), else its exit code and last line."""
    lines = [line for line in stderr.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith(ERROR_PREFIX)]
    if errors:
        return errors[-1][len(ERROR_PREFIX) :]
    return f'the graph run exited {code}' + (f': {lines[-1]}' if lines else '')
