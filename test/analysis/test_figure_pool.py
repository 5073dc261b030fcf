"""The figures drawn by worker processes (vehicle_sim/analysis/figure_pool.py): the same files
as drawn in one process, failures as one OutputError, no process left behind."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from vehicle_sim.analysis import figure_pool, figure_specs, plots
from vehicle_sim.analysis.timeseries import TimeSeries, synthetic
from vehicle_sim.cli.main import main
from vehicle_sim.errors import OutputError, ParameterError


@pytest.fixture(scope='module')
def run() -> TimeSeries:
    return synthetic(duration=3.0, steer=0.02)


def _gone(group: int) -> bool:
    """Whether no process of process group ``group`` is left."""
    try:
        os.killpg(group, 0)
    except ProcessLookupError:
        return True
    return False


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.mark.parametrize('workers', [2, 3, len(figure_specs.FIGURES) + 2])
def test_workers_write_the_same_bytes_as_one_process(
    run: TimeSeries, tmp_path: Path, workers: int
) -> None:
    alone = plots.plot_all(run, tmp_path / 'one')
    with figure_pool.FigurePool(workers) as pool:
        assert pool.parallel
        group = pool._pid
        drawn = pool.plot_all(run, tmp_path / 'many')
        assert len(pool.cpu) == workers  # every worker answered
    assert [p.name for p in drawn] == [p.name for p in alone]  # same names, same order
    assert drawn == [tmp_path / 'many' / p.name for p in alone]
    one, many = _files(tmp_path / 'one'), _files(tmp_path / 'many')
    assert len(one) == len(figure_specs.FIGURES) + 2
    assert one == many
    assert group is not None and _gone(group)


def test_one_worker_draws_here(run: TimeSeries, tmp_path: Path) -> None:
    with figure_pool.FigurePool(1) as pool:
        assert not pool.parallel
        drawn = pool.plot_all(run, tmp_path)
    assert [p.stem for p in drawn] == figure_specs.names([run])


def test_a_failing_figure_is_one_output_error(
    run: TimeSeries, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    original = plots.draw

    def draw(runs: list[tuple[TimeSeries, str]], name: str, out: Path, **page: object) -> Path:
        if name == 'yaw_rate':
            raise ZeroDivisionError('boom')
        return original(runs, name, out, **page)  # type: ignore[arg-type]

    monkeypatch.setattr(plots, 'draw', draw)  # before the fork: the workers draw with it
    with figure_pool.FigurePool(2) as pool:
        group = pool._pid
        with pytest.raises(OutputError, match=r'yaw_rate\.png: cannot draw figure: .*boom'):
            pool.plot_all(run, tmp_path)
    assert group is not None and _gone(group)


@pytest.mark.parametrize('who', ['first', 'other'])
def test_a_worker_that_dies_is_one_output_error(
    run: TimeSeries, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, who: str
) -> None:
    original = plots.draw

    def die(runs: list[tuple[TimeSeries, str]], name: str, out: Path, **page: object) -> Path:
        if (os.getpgid(0) == os.getpid()) == (who == 'first'):  # the first leads the group
            os._exit(7)
        return original(runs, name, out, **page)  # type: ignore[arg-type]

    monkeypatch.setattr(plots, 'draw', die)
    with figure_pool.FigurePool(2) as pool:
        assert pool._pid is not None
        group = pool._pid
        with pytest.raises(OutputError, match='a figure worker ended without drawing'):
            pool.plot_all(run, tmp_path)
    if who == 'other':  # the first worker waited for it: nothing left
        assert _gone(group)


def test_a_worker_that_cannot_start_drawing_is_one_output_error(
    run: TimeSeries, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """As when matplotlib does not import in the worker: its error, not a traceback."""

    def broken(name: str) -> None:
        raise ImportError('No module named matplotlib')

    monkeypatch.setattr(plots, 'build', broken)
    monkeypatch.setattr(plots, '_PAGES', {})  # no page drawn yet, as in a fresh process
    with figure_pool.FigurePool(2) as pool:
        group = pool._pid
        # as the pages are built (before the series came) or at the first figure (after)
        with pytest.raises(OutputError, match=r'cannot draw (the figures|figure): ImportError'):
            pool.plot_all(run, tmp_path)
    assert group is not None and _gone(group)


def test_a_pool_closed_without_work_leaves_no_process() -> None:
    pool = figure_pool.FigurePool(2)
    group = pool._pid
    pool.close()
    pool.close()  # safe twice
    assert group is not None and _gone(group)


def test_an_error_while_reading_closes_the_pool() -> None:
    with pytest.raises(KeyError), figure_pool.FigurePool(2) as pool:
        group = pool._pid
        raise KeyError('a bag error, say')
    assert group is not None and _gone(group)


def test_worker_count() -> None:
    assert figure_pool.worker_count(1) == 1
    assert figure_pool.worker_count(3) == 3
    assert figure_pool.worker_count(1000) == figure_pool.MAX_WORKERS
    assert figure_pool.worker_count(0) == min(len(os.sched_getaffinity(0)), 12)
    with pytest.raises(ParameterError, match=r'--jobs -1: must be >= 0'):
        figure_pool.worker_count(-1)


def test_the_cli_names_a_worker_failure_in_one_error_line(
    run: TimeSeries,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capfd: pytest.CaptureFixture[str],
) -> None:
    def fail(runs: list[tuple[TimeSeries, str]], name: str, out: Path, **page: object) -> Path:
        raise RuntimeError(f'no {name} today')

    monkeypatch.setattr(plots, 'draw', fail)
    csv = run.to_csv(tmp_path / 'run.csv')
    assert main(['analyse', str(csv), '--out', str(tmp_path / 'o'), '--jobs', '2']) == 1
    err = capfd.readouterr().err  # the workers' stderr too (file descriptor 2)
    assert err.count('error:') == 1 and 'Traceback' not in err
    (line,) = [line for line in err.splitlines() if line.startswith('error: ')]
    assert 'cannot draw figure' in line and 'no slip_angle today' in line


def test_the_cli_refuses_a_negative_jobs(
    run: TimeSeries, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    csv = run.to_csv(tmp_path / 'run.csv')
    assert main(['analyse', str(csv), '--jobs', '-2']) == 2
    assert (
        capsys.readouterr().err
        == 'error: --jobs -2: must be >= 0 (0: one per CPU, 1: no worker)\n'
    )
    assert not (tmp_path / 'run_analysis').exists()


def test_analyse_imports_no_matplotlib_nor_scipy_signal_in_its_own_process(
    run: TimeSeries, tmp_path: Path
) -> None:
    """The main process reads and measures; matplotlib loads in the worker (at the same time),
    and scipy.signal only for the manoeuvres that need it (a sweep, a sine with dwell)."""
    csv = run.to_csv(tmp_path / 'run.csv')
    code = (
        'import sys; from vehicle_sim.cli.main import main; '
        f'code = main(["analyse", {str(csv)!r}, "--jobs", "2"]); '
        'print(sorted(m for m in ("matplotlib", "scipy.signal") if m in sys.modules)); '
        'sys.exit(code)'
    )
    done = subprocess.run(
        [sys.executable, '-c', code], capture_output=True, text=True, check=True, timeout=120
    )
    assert done.stdout.splitlines()[-1] == '[]'
    assert len(list((tmp_path / 'run_analysis').glob('*.png'))) == len(figure_specs.FIGURES) + 2


_LIGHT = """
import sys
from pathlib import Path
from vehicle_sim.analysis import figure_pool
figure_pool._lighter_matplotlib()
from matplotlib.lines import Line2D
from vehicle_sim.analysis import plots
from vehicle_sim.analysis.timeseries import synthetic
print('Properties:' in (Line2D.set.__doc__ or ''), 'mpl_toolkits.mplot3d' in sys.modules)
plots.plot_all(synthetic(duration=3.0, steer=0.02), Path(sys.argv[1]))
"""


def test_the_workers_lighter_matplotlib_draws_the_same_bytes(
    run: TimeSeries, tmp_path: Path
) -> None:
    """matplotlib imported as a figure worker imports it (no property tables in its artists'
    docstrings, no 3D axes, checked in a fresh process) draws every figure as the full import
    does, and says nothing on stderr (the warning of the 3D axes not imported is silenced)."""
    done = subprocess.run(
        [sys.executable, '-c', _LIGHT, str(tmp_path / 'light')],
        capture_output=True, text=True, check=True, env=dict(os.environ, MPLBACKEND='Agg'),
    )  # fmt: skip
    assert done.stdout.split() == ['False', 'False']  # no docstrings' tables, no 3D axes
    assert done.stderr == ''
    from matplotlib.lines import Line2D

    assert 'Properties:' in (Line2D.set.__doc__ or '')  # as they are in a full import
    plots.plot_all(run, tmp_path / 'full')
    assert _files(tmp_path / 'light') == _files(tmp_path / 'full')
    assert len(_files(tmp_path / 'full')) == len(figure_specs.FIGURES) + 2
