"""The live session's status lines from the chassis' progress log
(vehicle_sim/launcher/feedback.py), without a graph: the log is written here."""

from __future__ import annotations

import io
from pathlib import Path

from vehicle_sim.launcher.feedback import LiveFeedback
from vehicle_sim.launcher.watch import last_progress, last_report
from vehicle_sim.nodes.live_status import Progress


def _log(path: Path, *progress: Progress) -> None:
    path.write_text(''.join(p.line() + '\n' for p in progress))


def test_status_lines_once_a_period_and_the_sim_time_for_the_watch(tmp_path: Path) -> None:
    log, out = tmp_path / 'chassis.stdout', io.StringIO()
    feedback = LiveFeedback(log, 1.0, out, period_s=2.0)
    assert feedback.update() is None  # no log yet
    _log(log, Progress(0.0, 0.0, 20.0))
    assert feedback.update() == 0.0
    _log(log, Progress(0.0, 0.0, 20.0), Progress(2.0, 2.0, 20.0))
    assert feedback.update() == 2.0
    assert feedback.update() == 2.0  # the same line again: no second status
    _log(log, Progress(2.5, 4.0, 10.0))
    assert feedback.update() == 2.5
    assert out.getvalue().splitlines() == [
        'live: sim 2.0 s, 1.00x real time, 72.0 km/h',
        'live: warning: running at 0.25x real time (asked 1x): the machine is too slow or too '
        'loaded (sim 2.5 s, 36.0 km/h)',
    ]
    assert feedback.finish(None) == 2.5


def test_a_closed_output_ends_the_lines(tmp_path: Path) -> None:
    log, out = tmp_path / 'chassis.stdout', io.StringIO()
    feedback = LiveFeedback(log, 0.0, out, period_s=1.0)
    out.close()
    _log(log, Progress(0.0, 0.0, 1.0))
    feedback.update()
    _log(log, Progress(5.0, 1.0, 1.0))
    assert feedback.update() == 5.0
    assert feedback.out is None


def test_the_last_report_and_the_sim_time_of_older_lines(tmp_path: Path) -> None:
    log = tmp_path / 'chassis.stdout'
    log.write_text('progress 0.250000\n')
    assert last_progress(log) == 0.25
    assert last_report(log) is None
    _log(log, Progress(1.5, 2.0, 3.0))
    assert last_report(log) == Progress(1.5, 2.0, 3.0)
    assert last_progress(log) == 1.5


def test_the_lines_name_the_command_that_runs(tmp_path: Path) -> None:
    # drive runs the live session; its status lines said ``live:`` before
    log, out = tmp_path / 'chassis.stdout', io.StringIO()
    feedback = LiveFeedback(log, 1.0, out, period_s=1.0, label='drive')
    _log(log, Progress(0.0, 0.0, 20.0))
    feedback.update()
    _log(log, Progress(0.0, 0.0, 20.0), Progress(1.0, 1.0, 20.0))
    feedback.update()
    assert out.getvalue().splitlines() == ['drive: sim 1.0 s, 1.00x real time, 72.0 km/h']
