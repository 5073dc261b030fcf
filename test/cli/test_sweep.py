from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest
import tiers
from nodes.graph_helpers import domain_range
from ports import free_port
from sweep.conftest import MIXED_GRID, write_spec

from vehicle_sim.cli.main import main
from vehicle_sim.sweep import cluster, run, table
from vehicle_sim.sweep.engines import run_block
from vehicle_sim.sweep.spec import load_spec


@pytest.mark.parametrize(
    ('body', 'named'),
    [
        ({'grid': {'chassis.mas': [1.0]}}, "unknown key 'chassis.mas'"),
        ({'grid': {'chassis.mass': []}}, 'grid.chassis.mass = []'),
        ({'samples': {'n': 3, 'initial.u': {'uniform': [2, 1]}}}, "{'uniform': [2, 1]}"),
    ],
)
def test_a_bad_sweep_file_is_one_error_line_and_nothing_starts(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], body: dict[str, Any], named: str
) -> None:
    spec = write_spec(tmp_path, body)
    assert main(['sweep', str(spec), '--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith('error: ') and named in err[0]
    assert not (tmp_path / 'out').exists()


@pytest.mark.parametrize(
    ('option', 'named'),
    [(['--workers', '0'], '--workers 0: must be >= 1'), (['--domains', '5'], "--domains '5'")],
)
def test_a_bad_option_is_refused_before_the_file_is_read(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], option: list[str], named: str
) -> None:
    assert main(['sweep', str(tmp_path / 'none.yaml'), '--out', str(tmp_path), *option]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [f'error: {err[0][7:]}'] and named in err[0]


@pytest.mark.parametrize(
    ('address', 'named'),
    [('foo', "missing port number in address 'foo'"), ('http://h:1', 'unknown address scheme')],
)
def test_a_scheduler_address_dask_cannot_use_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], address: str, named: str
) -> None:
    spec = write_spec(tmp_path, {'grid': {'duration': [0.2]}})
    out = tmp_path / 'out'
    assert main(['sweep', str(spec), '--out', str(out), '--scheduler', address]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == [err[0]] and err[0].startswith(f'error: --scheduler {address!r}: ')
    assert named in err[0] and not out.exists()


def _state(folder: Path) -> dict[str, tuple[bytes, int]]:
    """Every file in ``folder``: its bytes and modification time [ns]."""
    return {p.name: (p.read_bytes(), p.stat().st_mtime_ns) for p in folder.iterdir()}


@pytest.mark.parametrize('earlier', [False, True])
def test_a_scheduler_no_one_answers_is_one_error_line_and_nothing_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
    earlier: bool,
) -> None:  # fmt: skip
    """A port on loopback nothing listens on: the sweep gives up after the connect timeout,
    the folder as it was (none; or an earlier run's finished row, kept for a rerun)."""
    monkeypatch.setattr(cluster, 'CONNECT_TIMEOUT_S', 0.5)
    spec = write_spec(tmp_path, {'grid': {'chassis.mass': [1200.0, 1400.0]}})
    out = tmp_path / 'out'
    if earlier:  # the first case done in this process, as a sweep's worker would
        sweep = load_spec(spec)
        block = run.blocks_of(sweep, 'inprocess', sweep.cases()[:1], range(0))[0]
        out.mkdir()
        table.write(out / 'results.parquet', run_block(block), sweep.keys)
    before = _state(out) if earlier else None
    address = f'tcp://127.0.0.1:{free_port()}'
    assert main(['sweep', str(spec), '--out', str(out), '--scheduler', address]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == [err[0]] and err[0].startswith(f'error: --scheduler {address}: ')
    assert 'within 0.5 s' in err[0]
    if earlier:
        assert _state(out) == before
    else:
        assert not out.exists()


def _wait_gone(pids: list[int], timeout: float) -> list[int]:
    """The pids still running after waiting up to ``timeout`` s for each to end (pidfd)."""
    left = []
    for pid in pids:
        try:
            fd = os.pidfd_open(pid)
        except ProcessLookupError:
            continue
        try:
            if not select.select([fd], [], [], timeout)[0]:
                left.append(pid)
        finally:
            os.close(fd)
    return left


@pytest.mark.slow
def test_ctrl_c_closes_the_cluster_and_keeps_the_rows_done(tmp_path: Path) -> None:
    grid = {'chassis.mass': [1000.0 + 10 * i for i in range(40)], 'duration': [2.0]}
    spec = write_spec(tmp_path, {'grid': grid})
    out = tmp_path / 'out'
    command = [sys.executable, '-m', 'vehicle_sim.cli.main', 'sweep', str(spec), '--out', str(out)]
    # a process group of its own, signalled whole, as a terminal's Ctrl-C signals its group
    proc = subprocess.Popen(
        [*command, '--workers', '2'], stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    assert proc.stderr is not None
    for line in proc.stderr:  # the first progress line past 0: the workers run cases
        if line.startswith('sweep: ') and not line.startswith(('sweep: 0/', 'sweep: 40 of')):
            break
    children = tiers._descendants(proc.pid)
    assert len(children) >= 2  # the two workers (and their nannies)
    os.killpg(proc.pid, signal.SIGINT)
    rest = proc.stderr.read()
    assert proc.wait(timeout=120) == 128 + signal.SIGINT, rest
    assert 'Traceback' not in rest, rest  # the workers' KeyboardInterrupts printed theirs
    assert _wait_gone(children, 30.0) == []
    rows = pq.read_table(out / 'results.parquet').to_pylist()
    assert 0 < len(rows) < 40 and {r['status'] for r in rows} == {'ok'}


@pytest.mark.graph
@pytest.mark.slow
def test_the_graph_engine_gives_the_inprocess_numbers(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Two graphs at once (2 workers), each in a domain of the test range it reserved."""
    spec = write_spec(tmp_path, {'grid': {'chassis.mass': MIXED_GRID['chassis.mass']}})
    first, count = domain_range()
    graph = ['--engine', 'graph', '--domains', f'{first}:{count}', '--workers', '2']
    assert main(['sweep', str(spec), '--out', str(tmp_path / 'g'), *graph]) == 0
    assert main(['sweep', str(spec), '--out', str(tmp_path / 'i'), '--workers', '1']) == 0
    assert '3 cases: 3 run, 0 kept from an earlier run, 1 failed' in capsys.readouterr().out
    g, i = (pq.read_table(tmp_path / d / 'results.parquet').to_pylist() for d in 'gi')
    assert [r['status'] for r in g] == [r['status'] for r in i] == ['ok', 'ok', 'failed']
    assert g[2]['error'] == i[2]['error'] and 'chassis.mass = -5.0' in g[2]['error']
    for got, want in zip(g[:2], i[:2], strict=True):
        # the same run: bit for bit; its series read back from a bag (stamps in ns, yaw from
        # the quaternion) differ from the runner's in the last bits only
        numbers = {k: v for k, v in want.items() if isinstance(v, float)}
        assert {k: got[k] for k in numbers} == pytest.approx(numbers, rel=1e-9, abs=1e-12)
        assert {k: v for k, v in got.items() if k not in numbers} == {
            k: v for k, v in want.items() if k not in numbers
        }
