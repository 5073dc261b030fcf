"""``vehicle-sim simulate``: a diverging run is an error naming step, time and quantity, exit 1,
and the CSV keeps every step before the first non-finite one; memory per step; ``--csv`` paths it
cannot write (the CSV itself: test/test_runner.py)."""

from __future__ import annotations

import re
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import yaml
from diverging import DIVERGE_STEP, write_diverging

from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.cli.main import build_parser, main
from vehicle_sim.params import param_specs
from vehicle_sim.physics.step import COLUMNS
from vehicle_sim.runner import BYTES_PER_STEP
from vehicle_sim.scenario import load_scenario, resolve_scenario

REPO = Path(__file__).resolve().parents[2]
SCENARIO = 'ex4_step_steer_small'
MESSAGE = (
    'error: diverging: the simulation diverged at step 1034 (t = 1.034 s): ax = nan, the first '
    'non-finite quantity (also ay, fx_front, fx_rear)'
)


@pytest.fixture
def diverging(tmp_path: Path) -> Path:
    return write_diverging(tmp_path)


def test_diverging_run_exits_1_and_keeps_the_finite_rows(
    diverging: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / 'run.csv'
    assert main(['simulate', str(diverging), '--csv', str(out)]) == 1
    captured = capsys.readouterr()
    assert captured.out == ''
    assert captured.err == f'{MESSAGE}; wrote steps 0 to {DIVERGE_STEP - 1} to {out}\n'
    ts = TimeSeries.from_csv(out)
    assert ts.n_samples == DIVERGE_STEP
    assert ts.t[-1] == pytest.approx(1.033)
    assert all(np.isfinite(values).all() for values in ts.values())


def test_diverging_run_without_csv(diverging: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['simulate', str(diverging)]) == 1
    assert capsys.readouterr().err == MESSAGE + '\n'


def test_help_states_the_memory_per_step(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        build_parser().parse_args(['simulate', '--help'])
    help_text = ' '.join(capsys.readouterr().out.split())
    assert BYTES_PER_STEP == 8 * len(COLUMNS)
    assert f'{BYTES_PER_STEP} bytes per step ({len(COLUMNS)} float64 columns)' in help_text
    assert f'{BYTES_PER_STEP * 3.6e6 / 1e9:.2f} GB for 3600 s at 1 ms' in help_text


# A figure of the memory per step, a column count or a 3600 s run's size, wherever it is stated.
FIGURES = re.compile(
    r'(?P<bytes>\d+) bytes per step|(?P<columns>\d+) float64 columns|(?P<gb>\d+\.\d+) GB for '
    r'3600 s at 1 ms|(?P<parens>\d+) B\s+per step'
)


def test_the_docs_state_the_memory_per_step_derived_from_the_columns() -> None:
    """Every page (and docstring) that gives the memory per step gives 8 x len(COLUMNS)."""
    want = {
        'bytes': str(BYTES_PER_STEP),
        'parens': str(BYTES_PER_STEP),
        'columns': str(len(COLUMNS)),
        'gb': f'{BYTES_PER_STEP * 3.6e6 / 1e9:.2f}',
    }
    files = [
        REPO / 'README.md',
        *(REPO / 'docs').rglob('*.md'),
        *(REPO / 'vehicle_sim').rglob('*.py'),
    ]
    found = []
    for path in files:
        text = ' '.join(path.read_text(encoding='utf-8').split())
        for match in FIGURES.finditer(text):
            kind, value = next((k, v) for k, v in match.groupdict().items() if v is not None)
            found.append((path.relative_to(REPO).as_posix(), kind, value))
    assert any(where == 'docs/guide/running.md' for where, _, _ in found)
    assert [f for f in found if f[2] != want[f[1]]] == []


def test_simulate_keeps_bytes_per_step_only(tmp_path: Path) -> None:
    """Peak allocation of `simulate --csv` on a 30 s run: the result's float64 array
    (BYTES_PER_STEP per step) plus chunks; no per-row Python objects, no second copy for the
    summary."""
    data = yaml.safe_load(resolve_scenario('ex4_step_steer_small').read_text())
    path = tmp_path / 'long.yaml'
    path.write_text(yaml.safe_dump({**data, 'duration': 0.1}))
    assert main(['simulate', str(path)]) == 0  # imports every module first: not per step
    path.write_text(yaml.safe_dump({**data, 'duration': 30.0}))
    tracemalloc.start()
    try:
        assert main(['simulate', str(path), '--csv', str(tmp_path / 'long.csv')]) == 0
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < BYTES_PER_STEP * 30001 + 3_000_000


@pytest.mark.parametrize(
    ('where', 'reason'),
    [
        ('a directory', 'is a directory; give a file name'),
        ('in a read-only folder', 'not writable (read-only or no permission)'),
        ('below a read-only folder', 'Read-only file system'),
        ('under a regular file', 'a file is in the way'),
    ],
)
def test_unwritable_csv_is_refused_before_the_run(
    tmp_path: Path,
    read_only_dir: Path,
    capsys: pytest.CaptureFixture[str],
    where: str,
    reason: str,
) -> None:
    (tmp_path / 'notes.txt').write_text('a regular file')
    csv = {
        'a directory': tmp_path,
        'in a read-only folder': read_only_dir / 'run.csv',
        'below a read-only folder': read_only_dir / 'out' / 'run.csv',
        'under a regular file': tmp_path / 'notes.txt' / 'run.csv',
    }[where]
    assert main(['simulate', SCENARIO, '--csv', str(csv)]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith(f'error: --csv {csv}: ')
    assert reason in captured.err and 'Traceback' not in captured.err
    assert captured.out == ''  # refused before the run


def test_the_csv_has_a_sidecar_with_scenario_and_vehicle(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    csv = tmp_path / 'run.csv'
    assert main(['simulate', 'ex4_fwd_1000', '--csv', str(csv)]) == 0
    sidecar = yaml.safe_load((tmp_path / 'run.run.yaml').read_text())
    assert sidecar['scenario'] == 'ex4_fwd_1000'
    assert sidecar['scenario_file'] == resolve_scenario('ex4_fwd_1000').read_text()
    scenario = load_scenario('ex4_fwd_1000')
    vehicle = scenario.load_vehicle()
    assert sidecar['vehicle'] == {s.name: s.default for s in param_specs(vehicle)}
    assert sidecar['vehicle']['chassis.drive_split_front'] == 1.0  # the scenario's override
    assert TimeSeries.from_csv(csv).n_samples == scenario.steps + 1
