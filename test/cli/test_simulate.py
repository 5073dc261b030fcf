"""``vehicle-sim simulate --csv`` paths it cannot write (the CSV itself: test/test_runner.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from vehicle_sim.cli.main import main

SCENARIO = 'ex4_step_steer_small'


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
    assert main(['simulate', SCENARIO, '--csv', str(csv)]) == 1
    captured = capsys.readouterr()
    assert captured.err.startswith(f'error: --csv {csv}: ')
    assert reason in captured.err and 'Traceback' not in captured.err
    assert captured.out == ''  # refused before the run
