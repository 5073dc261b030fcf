"""``vehicle-sim report``: in-process and graph runs write report.html with existing figures."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from nodes.graph_helpers import fresh_domain_id

from vehicle_sim.analysis import bag_io
from vehicle_sim.analysis.timeseries import TimeSeries, synthetic
from vehicle_sim.bag import metadata
from vehicle_sim.cli import report
from vehicle_sim.errors import ScenarioError
from vehicle_sim.params import load_vehicle
from vehicle_sim.report import course
from vehicle_sim.run_info import RunInfo
from vehicle_sim.scenario import load_scenario

from .conftest import assert_drawn


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    report.add_arguments(parser)
    return parser.parse_args(list(argv))


def _images(page: str) -> list[str]:
    return re.findall(r'<img src="([^"]+)"', page)


def test_defaults() -> None:
    args = parse()
    assert args.engine == 'graph' and args.out == Path('out') / 'report'
    assert (args.jobs, args.scheduler) == (None, None)  # in-process: the embedded cluster


def assert_figures(out: Path, images: list[str], saved: dict[Path, Figure]) -> None:
    """Each figure the page shows was written as drawn: a PNG of its size with data."""
    shown = [out / src for src in images]
    assert shown and set(shown) <= set(saved)
    for path in shown:
        assert_drawn(path, saved[path])


def assert_yaw_rate_drawn(fig: Figure, ts: TimeSeries) -> None:
    """The yaw-rate figure's line is the run's r: decimated, each point a sample (t, r)."""
    (ax,) = fig.axes
    (line,) = ax.get_lines()
    t, r = line.get_xdata(), line.get_ydata()
    index = np.searchsorted(ts.t, t)
    np.testing.assert_array_equal(ts.t[index], t)
    np.testing.assert_array_equal(ts['r'][index], r)
    assert (t[0], t[-1]) == (ts.t[0], ts.t[-1]) and np.ptp(r) > 0


def test_inprocess_report(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], saved_figures: dict[Path, Figure]
) -> None:
    out = tmp_path / 'tmp'
    args = parse(
        '--engine',
        'inprocess',
        '--cases',
        'ex4_step_steer_small,ex4_braking',
        '--out',
        str(out),
        '--jobs',
        '1',
    )  # fmt: skip  (saved_figures: this process)
    assert report.main(args) == 0
    page = (out / 'report.html').read_text()
    assert 'ex4_step_steer_small' in page and 'ex4_braking' in page
    images = _images(page)
    assert_figures(out, images, saved_figures)
    _, inprocess, _ = course.run_case('ex4_step_steer_small', 'inprocess', out)
    assert_yaw_rate_drawn(saved_figures[out / 'ex4_step_steer_small' / 'yaw_rate.png'], inprocess)
    assert {Path(src).parts[0] for src in images} == {'ex4_step_steer_small', 'ex4_braking'}
    captured = capsys.readouterr()
    assert re.search(r'\[1/2\] ex4_step_steer_small: [\d.]+ s wall', captured.err)
    assert re.search(r'\[2/2\] ex4_braking: [\d.]+ s wall', captured.err)
    assert str(out / 'report.html') in captured.out
    assert not (out / 'bags').exists()  # in-process: no recording


@pytest.mark.parametrize(
    ('argv', 'match'),
    [(('--only', 'exercise,bogus'), 'unknown group; allowed: exercise, handling, drag'),
     (('--cases', 'no_such_case'), "scenario 'no_such_case' not found")],
)  # fmt: skip
def test_bad_selection_raises(argv: tuple[str, ...], match: str, tmp_path: Path) -> None:
    args = parse('--engine', 'inprocess', '--out', str(tmp_path), *argv)
    with pytest.raises(ScenarioError, match=match):
        report.main(args)


@pytest.mark.slow
@pytest.mark.graph
def test_graph_report_from_bag(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    saved_figures: dict[Path, Figure],
) -> None:
    # A domain of our own: no cross-talk with other graph tests running at the same time.
    monkeypatch.setenv('ROS_DOMAIN_ID', str(fresh_domain_id()))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    out = tmp_path / 'graph'
    args = parse('--engine', 'graph', '--cases', 'ex4_step_steer_small', '--out', str(out))
    assert report.main(args) == 0
    bag = out / 'bags' / 'ex4_step_steer_small'
    assert list(bag.glob('*.mcap'))
    page = (out / 'report.html').read_text()
    assert 'ex4_step_steer_small' in page
    assert_figures(out, _images(page), saved_figures)
    assert '[1/1] ex4_step_steer_small' in capsys.readouterr().err
    # The graph runs the same step function: the recorded yaw rate is the in-process one.
    _, inprocess, _ = course.run_case('ex4_step_steer_small', 'inprocess', out)
    recorded = bag_io.read_bag(bag).resample()
    assert recorded.n_samples == inprocess.n_samples
    np.testing.assert_allclose(recorded['r'], inprocess['r'], rtol=0, atol=1e-12)
    assert_yaw_rate_drawn(saved_figures[out / 'ex4_step_steer_small' / 'yaw_rate.png'], recorded)


def test_a_graph_case_takes_the_vehicle_its_bag_recorded(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The case's wheelbase and mu come from the bag, not from the scenario file (here they
    differ: the recording stands in for the graph run)."""
    recorded = load_vehicle('handling_vehicle2')

    def fake_run_graph(name: str, bag: Path, **_: object) -> None:
        bag_io.write_bag(synthetic(duration=0.5), bag)
        info = metadata.read(bag)
        info.custom_data = RunInfo.of(load_scenario(name), recorded).strings()
        metadata.write(bag, info)

    monkeypatch.setattr(course, 'run_graph', fake_run_graph)
    scenario, _, vehicle = course.run_case('ex4_step_steer_small', 'graph', tmp_path)
    assert vehicle == recorded
    info = course.case_info(scenario, vehicle)
    assert (info.wheelbase, info.mu) == (pytest.approx(2.2), 1.0)
