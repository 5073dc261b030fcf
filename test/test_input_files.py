"""Every path a user names as input must be a regular file: a FIFO is refused, never opened.

``open()`` of a FIFO blocks until a writer comes: each command has pytest-timeout's limit
(signal method: SIGALRM interrupts the blocked open), so on code that opens the FIFO the test
fails by name instead of hanging.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from vehicle_sim.analysis.timeseries import synthetic
from vehicle_sim.cli.main import main
from vehicle_sim.errors import BagError, ScenarioError
from vehicle_sim.input_files import regular_file


@pytest.fixture
def fifo(tmp_path: Path, request: pytest.FixtureRequest) -> Path:
    """A FIFO named ``request.param`` (nobody ever writes to it)."""
    path = tmp_path / request.param
    os.mkfifo(path)
    return path


@pytest.mark.parametrize(
    ('fifo', 'argv', 'what'),
    [
        ('slip.csv', ['fit-tyre', '--csv', '{fifo}'], 'slip CSV'),
        ('run.csv', ['analyse', '{fifo}'], 'CSV'),
        ('run', ['analyse', '{fifo}'], 'bag (a .mcap file or a directory)'),
        ('run.mcap', ['analyse', '{fifo}'], 'bag (a .mcap file or a directory)'),
        ('run.csv', ['compare', '{fifo}', '{fifo}'], 'CSV'),
        ('bag_0.mcap', ['analyse', '{dir}'], 'MCAP file'),
        ('metadata.yaml', ['bag', 'info', '{dir}'], 'bag metadata'),
        ('run.run.yaml', ['analyse', '{dir}/run.csv'], 'run info'),
        ('s.yaml', ['simulate', '{fifo}'], 'scenario file'),
        ('v.yaml', ['simulate', 'ex4_braking', '--vehicle', '{fifo}'], 'vehicle parameter file'),
    ],
    indirect=['fifo'],
    ids=['fit-tyre', 'analyse-csv', 'analyse-bag', 'analyse-mcap', 'compare', 'bag-file',
         'metadata', 'sidecar', 'scenario', 'vehicle'],
)  # fmt: skip
@pytest.mark.timeout(20)  # a blocked open never returns: fail by name
def test_a_fifo_input_is_refused(
    fifo: Path, argv: list[str], what: str, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = fifo.parent
    if fifo.name == 'run.run.yaml':
        synthetic(duration=0.1).to_csv(folder / 'run.csv')
    if fifo.name == 'metadata.yaml':
        (folder / 'bag_0.mcap').write_bytes(b'')
    code = main([a.format(fifo=fifo, dir=folder) for a in argv])
    err = capsys.readouterr().err
    assert code == 2, err  # BAD_INPUT: a refused input
    assert err.strip().splitlines()[-1] == (
        f'error: {fifo}: cannot read {what}: it is a FIFO (named pipe); expected a regular file'
    )


def test_regular_file_names_what_each_path_is(tmp_path: Path) -> None:
    (tmp_path / 'ok.yaml').write_text('a: 1\n')
    assert regular_file(tmp_path / 'ok.yaml', BagError, 'x') == tmp_path / 'ok.yaml'
    with pytest.raises(ScenarioError, match=r'/gone.yaml: no such scenario file$'):
        regular_file(tmp_path / 'gone.yaml', ScenarioError, 'scenario file')
    with pytest.raises(BagError, match=r': cannot read CSV: it is a directory; expected a'):
        regular_file(tmp_path, BagError, 'CSV')
    with pytest.raises(BagError, match=r'/dev/null: cannot read CSV: it is a character device'):
        regular_file('/dev/null', BagError, 'CSV')
