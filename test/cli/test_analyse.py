"""``vehicle-sim analyse`` on synthetic bags and CSVs: figures, metrics, CSV, errors."""

from __future__ import annotations

import argparse
import gc
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from vehicle_sim.analysis import bag_io, plots, runs
from vehicle_sim.analysis.timeseries import TimeSeries, synthetic
from vehicle_sim.cli import analyse
from vehicle_sim.cli.main import main
from vehicle_sim.manoeuvres import summary
from vehicle_sim.run_info import RunInfo

from .conftest import SPEED, STEER_RAD, WHEELBASE_M, RecordedRun

N_FIGURES = len(plots.FIGURES) + 2  # time figures + body side slip + path
EXERCISE_FIGURES = ('slip_angle', 'longitudinal_slip', 'acceleration', 'yaw_rate')
NO_SCENARIO_NOTE_START = 'note: the run records no scenario'


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    analyse.add_arguments(parser)
    return parser.parse_args(list(argv))


@pytest.fixture(scope='module')
def run() -> TimeSeries:
    return synthetic(duration=3.0, steer=0.02)


@pytest.fixture(scope='module')
def bag(run: TimeSeries, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The synthetic run as a bag without a run record (as bags before run records were)."""
    path = tmp_path_factory.mktemp('bags') / 'step_steer'
    bag_io.write_bag(run, path)
    return path


# The synthetic run's scenario: a 0.02 rad steer step at 1 s (synthetic()'s defaults).
STEP_SCENARIO = """\
name: synthetic_step
duration: 3.0
dt: 0.001
vehicle: ex4_car
initial: {u: 20.0, v: 0.0, r: 0.0}
events:
  - {channel: steering_angle, type: step, time: 1.0, value: 0.02}
"""


@pytest.fixture(scope='module')
def step_bag(run: TimeSeries, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The synthetic run as a bag that records its step-steer scenario, but no vehicle."""
    path = tmp_path_factory.mktemp('bags') / 'recorded_step'
    bag_io.write_bag(run, path, RunInfo('synthetic_step', STEP_SCENARIO))
    return path


def test_analyse_bag(bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out, csv = tmp_path / 'figs', tmp_path / 'series.csv'
    assert analyse.main(parse(str(bag), '--out', str(out), '--csv', str(csv))) == 0
    pngs = sorted(out.glob('*.png'))
    assert len(pngs) == N_FIGURES
    assert all(p.stat().st_size > 1000 and p.read_bytes()[:4] == b'\x89PNG' for p in pngs)
    assert {name + '.png' for name in EXERCISE_FIGURES} <= {p.name for p in pngs}
    text = capsys.readouterr().out
    # No recorded scenario: the general metrics only, and a note saying so.
    assert f'note: {summary.NO_SCENARIO_NOTE}' in text
    for name in ('duration', 'peak_abs_ay', 'spin', 'saturation_time_rear'):
        assert metric(text, name)
    for name in ('yaw_rate_steady', 'rise_time', 'overshoot_pct', 'steer_verdict'):
        assert f'{name} ' not in text
    back = TimeSeries.from_csv(csv)
    assert back.n_samples == 3001


def test_a_recorded_step_steer_gets_the_step_response(
    step_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert analyse.main(parse(str(step_bag), '--out', str(tmp_path / 'a'))) == 0
    text = capsys.readouterr().out
    assert 'manoeuvre: step steer (recorded scenario)' in text
    assert NO_SCENARIO_NOTE_START not in text
    # synthetic(): a first-order lag of tau = 0.15 s: 10-90 % rise ln(9) tau, no overshoot
    assert float(metric(text, 'rise_time')) == pytest.approx(math.log(9.0) * 0.15, rel=1e-2)
    # the steady value is the last second's mean, a little below where the lag ends
    assert 0.0 <= float(metric(text, 'overshoot_pct')) < 0.1
    assert metric(text, 'steer_verdict') == 'understeer'  # gain 5 1/s < u/L = 6.67 1/s
    assert 'time_to_100m' not in text  # a drive metric: no drive here


def test_default_out_dir_is_inside_the_bag(bag: Path) -> None:
    assert analyse.main(parse(str(bag))) == 0
    assert len(list((bag / 'analysis').glob('*.png'))) == N_FIGURES


def test_analyse_runner_csv(run: TimeSeries, tmp_path: Path) -> None:
    csv = run.to_csv(tmp_path / 'run.csv')
    assert analyse.main(parse(str(csv), '--wheelbase', '2.5')) == 0
    assert len(list((tmp_path / 'run_analysis').glob('*.png'))) == N_FIGURES


@pytest.mark.parametrize('kind', ['truncated', 'garbage', 'missing', 'csv_columns'])
def test_bad_input_exits_2_with_one_error_line(
    bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], kind: str
) -> None:
    if kind == 'truncated':
        target = tmp_path / 'cut.mcap'
        data = (bag / 'step_steer_0.mcap').read_bytes()
        target.write_bytes(data[: len(data) // 2])
    elif kind == 'garbage':
        target = tmp_path / 'junk'
        target.mkdir()
        (target / 'junk_0.mcap').write_bytes(b'\x00' * 100)
    elif kind == 'missing':
        target = tmp_path / 'absent'
    else:
        target = tmp_path / 'short.csv'
        target.write_text('t,u\n0,20\n0.001,20\n')
    assert main(['analyse', str(target), '--out', str(tmp_path / 'o')]) == 2
    err = capsys.readouterr().err
    # A slow read (over 2 s: a loaded machine) shows its progress line first; the error is last.
    *before, last = err.splitlines()  # also splits the progress line's \r redraws
    assert all(line.startswith('reading bag: ') for line in before if line), err
    assert last.startswith('error: ') and err.count('error:') == 1
    assert 'Traceback' not in err
    assert target.name in last


def test_bad_wheelbase_exits_2(bag: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(['analyse', str(bag), '--wheelbase', '0']) == 2
    assert capsys.readouterr().err.startswith('error: --wheelbase')


@pytest.mark.parametrize(
    ('option', 'value', 'allowed'),
    [
        ('--wheelbase', 'nan', 'a finite number > 0 m'),
        ('--wheelbase', 'inf', 'a finite number > 0 m'),
        ('--wheelbase', '-2', 'a finite number > 0 m'),
        ('--mu', '-1', 'a finite number > 0'),
        ('--mu', '0', 'a finite number > 0'),
        ('--mu', 'nan', 'a finite number > 0'),
        ('--mu', 'inf', 'a finite number > 0'),
    ],
)
def test_bad_wheelbase_or_mu_is_refused(
    bag: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    option: str,
    value: str,
    allowed: str,
) -> None:
    out = tmp_path / 'figs'
    assert main(['analyse', str(bag), '--out', str(out), option, value]) == 2
    err = capsys.readouterr().err
    assert err == f'error: {option} must be {allowed}, got {float(value)}\n'
    assert not out.exists()  # refused before any work


def metric(text: str, name: str) -> str:
    (line,) = [line for line in text.splitlines() if line.startswith(f'{name} ')]
    return line.split()[1]


@pytest.mark.graph
def test_analyse_takes_the_recorded_vehicle(
    handling_v2_run: RecordedRun, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """handling_vehicle2's L = 2.2 m, not the 3.0 m default: the neutral-steer yaw rate is
    u delta / L with the scenario's u and delta."""
    assert handling_v2_run.code == 0, handling_v2_run.err
    assert analyse.main(parse(str(handling_v2_run.bag), '--out', str(tmp_path / 'a'))) == 0
    out = capsys.readouterr().out
    assert 'note: L = 2.2 m, mu = 1 from the recorded vehicle' in out
    neutral = float(metric(out, 'yaw_rate_neutral'))
    assert neutral == pytest.approx(SPEED * STEER_RAD / WHEELBASE_M, rel=1e-5)
    assert (
        analyse.main(
            parse(str(handling_v2_run.bag), '--out', str(tmp_path / 'a'), '--wheelbase', '3.5')
        )
        == 0
    )
    out = capsys.readouterr().out
    assert float(metric(out, 'yaw_rate_neutral')) == pytest.approx(SPEED * STEER_RAD / 3.5, 1e-5)


def test_an_old_bag_without_run_info_analyses_with_the_flags(
    step_bag: Path, run: TimeSeries, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The synthetic bag records no vehicle: the flags give it; without them the default
    wheelbase is used and said so."""
    argv = [str(step_bag), '--out', str(tmp_path / 'a')]
    assert analyse.main(parse(*argv, '--wheelbase', '2.5', '--mu', '1.0')) == 0
    out = capsys.readouterr().out
    assert 'note:' not in out
    speed, steer = float(run['u'][-1]), float(run['steering_angle'][-1])
    assert float(metric(out, 'yaw_rate_neutral')) == pytest.approx(speed * steer / 2.5, 1e-5)
    assert analyse.main(parse(*argv)) == 0
    out = capsys.readouterr().out
    assert 'note: the run records no vehicle: wheelbase L = 3 m (the default)' in out
    assert float(metric(out, 'yaw_rate_neutral')) == pytest.approx(speed * steer / 3.0, 1e-5)


# analyse in a process of its own, as the console script runs it; an exit handler registered
# before analyse's own runs after them (last in, first out) and says what they left
_OWN_PROCESS = """
import atexit, gc, os, sys
from vehicle_sim.cli.main import main
atexit.register(lambda: print('frozen at exit', gc.get_freeze_count() > 0))
code = main(['analyse', sys.argv[1], '--out', sys.argv[2], '--jobs', '2'])
print('OPENBLAS_NUM_THREADS', os.environ.get('OPENBLAS_NUM_THREADS'))
sys.exit(code)
"""


@pytest.mark.parametrize(('given', 'used'), [(None, '1'), ('3', '3')])
def test_analyse_spares_blas_threads_and_the_collector_at_exit(
    run: TimeSeries, tmp_path: Path, given: str | None, used: str
) -> None:
    """One OpenBLAS thread unless the user set a number, and the objects frozen as Python
    exits (no collection passes over them), in the command's own process."""
    csv = run.to_csv(tmp_path / 'run.csv')
    env = {k: v for k, v in os.environ.items() if k != 'OPENBLAS_NUM_THREADS'}
    if given is not None:
        env['OPENBLAS_NUM_THREADS'] = given
    done = subprocess.run(
        [sys.executable, '-c', _OWN_PROCESS, str(csv), str(tmp_path / 'o')],
        capture_output=True, text=True, check=True, env=env, timeout=120,
    )  # fmt: skip
    lines = done.stdout.splitlines()
    assert lines[-2:] == [f'OPENBLAS_NUM_THREADS {used}', 'frozen at exit True']
    assert len(list((tmp_path / 'o').glob('*.png'))) == N_FIGURES


def test_analyse_runs_without_the_collector_and_turns_it_back_on(
    bag: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    seen = []
    load = runs.load_run

    def load_run(path: Path, warn: runs.Warn = runs.warn_on_stderr) -> TimeSeries:
        seen.append(gc.isenabled())
        return load(path, warn)

    monkeypatch.setattr(runs, 'load_run', load_run)
    assert gc.isenabled()
    assert analyse.main(parse(str(bag), '--out', str(tmp_path / 'a'), '--jobs', '1')) == 0
    assert seen == [False]
    assert gc.isenabled()
