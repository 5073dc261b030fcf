"""The course's case lists and what the report takes from each case's vehicle."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from physics.constant_tyre import NAME, constant_model  # noqa: F401

from vehicle_sim.analysis.timeseries import TimeSeries, synthetic
from vehicle_sim.errors import BagWriteError, ParameterError, ScenarioError
from vehicle_sim.report import course
from vehicle_sim.scenario import load_scenario


def test_only_filters_default_lists() -> None:
    names, skipped = course.select_cases('exercise', None)
    assert set(names) | set(skipped) == set(course.CASES['exercise'])
    assert 'ex4_rwd_3000' in names


def test_the_default_report_is_the_course_without_iso4138() -> None:
    """The six ISO 4138 runs (1,200 s sim) only with --only iso4138."""
    names, skipped = course.select_cases(None, None)
    course_cases = {n for g in ('exercise', 'handling', 'drag') for n in course.CASES[g]}
    assert set(names) | set(skipped) == course_cases
    assert not set(names) & set(course.CASES['iso4138'])


def test_case_info_is_the_ex4_cars_preset() -> None:
    info = course.case_info(load_scenario('ex4_braking'))
    # ex4_car.yaml: a = b = 1.5 m, brush mu 1.2, radius 0.3 m, brake bias 0.75.
    assert (info.wheelbase, info.mu, info.radius_front, info.radius_rear) == (3.0, 1.2, 0.3, 0.3)
    assert info.brake_bias_front == 0.75


@pytest.mark.usefixtures('constant_model')
def test_case_info_takes_friction_and_radius_from_any_registered_model(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A newly registered tyre model needs no edit here: the registry gives radius and mu."""
    scenario = load_scenario('ex4_braking')
    vehicle = scenario.load_vehicle()
    axle = dataclasses.replace(vehicle.front_tyre, model=NAME)
    odd = dataclasses.replace(vehicle, front_tyre=axle, rear_tyre=axle)
    monkeypatch.setattr(type(scenario), 'load_vehicle', lambda self, ref=None: odd)
    info = course.case_info(scenario)
    # ConstantParams: radius 0.3 m, no friction limit (unsaturated).
    assert (info.radius_front, info.radius_rear, info.mu) == (0.3, 0.3, None)


class _Recorded:
    """What ``run_info.of_bag`` gives for a bag that records the ex4 car."""

    def params(self) -> object:
        return load_scenario('ex4_braking').load_vehicle()


def _graph_case_reading(
    monkeypatch: pytest.MonkeyPatch, ts: TimeSeries, tmp_path: Path
) -> TimeSeries:
    """``course.run_case`` with the graph engine, its run and bag replaced by ``ts``."""
    monkeypatch.setattr(course, 'run_graph', lambda *args, **kwargs: None)
    monkeypatch.setattr(course.bag_io, 'read_bag', lambda path, **kwargs: ts)
    monkeypatch.setattr(course.run_info, 'of_bag', lambda path: _Recorded())
    return course.run_case('ex4_braking', 'graph', tmp_path)[1]


def test_a_graph_case_with_a_hole_is_refused_not_interpolated(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """Samples 0.40 .. 0.60 s lost from the recording: the report's resampling would draw a
    straight line across them (issue 23, item 1's rule for analyse and compare)."""
    whole = synthetic(duration=1.0)
    keep = (whole.t <= 0.4 + 1e-9) | (whole.t >= 0.6 - 1e-9)
    holed = TimeSeries({name: v[keep] for name, v in whole.items()}, 'case bag')
    with pytest.raises(BagWriteError, match=r'case bag: no samples between t = 0\.4 \.\. 0\.6 s'):
        _graph_case_reading(monkeypatch, holed, tmp_path)


def test_an_intact_graph_case_is_its_own_samples(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    whole = synthetic(duration=1.0)
    ts = _graph_case_reading(monkeypatch, whole, tmp_path)
    # The uniform base t0 + k dt equals the samples to rounding (1 ms steps, 1 s).
    assert ts.n_samples == whole.n_samples
    assert np.allclose(ts.t, whole.t, rtol=0.0, atol=1e-12)
    assert np.allclose(ts['r'], whole['r'], rtol=0.0, atol=1e-12)


@pytest.mark.parametrize(('only', 'cases'), [('', None), (None, ''), (None, ',,,'), (' , ', None)])
def test_an_option_naming_nothing_is_refused(only: str | None, cases: str | None) -> None:
    """``--cases ''`` ran the default report (41 cases) instead."""
    option, given = ('--only', only) if only is not None else ('--cases', cases)
    with pytest.raises(ScenarioError, match=f'^{option} {given!r}: names nothing'):
        course.select_cases(only, cases)


def _files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob('*') if p.is_file()}


@pytest.mark.slow
def test_two_workers_write_the_report_one_writes(tmp_path: Path) -> None:
    """On a Dask cluster of two workers: the page, every case's figures and the summary figures
    (a step case's yaw rate over speed, a sweep pair's overlay and Bode figures) byte for byte,
    and the progress in order."""
    names = ['ex4_braking', 'handling_v1_step_u20', 'handling_v1_chirp_u20',
             'handling_v1_chirp_u20_lt']  # fmt: skip
    seen: dict[int, list[tuple[int, str]]] = {1: [], 2: []}
    for jobs in (1, 2):
        course.run_report(
            names, 'inprocess', tmp_path / str(jobs), jobs=jobs, stamp='2026-01-01T00:00:00',
            on_case=lambda index, name, wall_s, jobs=jobs: seen[jobs].append((index, name)),
        )  # fmt: skip
    sequential, parallel = _files(tmp_path / '1'), _files(tmp_path / '2')
    assert 'report.html' in sequential and 'summary/yaw_rate_vs_speed.png' in sequential
    assert 'summary/bode_handling_v1_chirp_u20.png' in sequential
    assert len([f for f in sequential if f.startswith('ex4_braking/')]) == 12
    assert sorted(parallel) == sorted(sequential)
    assert [f for f in sequential if parallel[f] != sequential[f]] == []
    assert seen[1] == seen[2] == list(enumerate(names, 1))


def test_workers_are_refused_with_the_graph_engine(tmp_path: Path) -> None:
    with pytest.raises(ParameterError, match=r'^--jobs 2: the graph engine runs one case at a'):
        course.run_report(['ex4_braking'], 'graph', tmp_path, jobs=2)
    with pytest.raises(ParameterError, match=r'^--scheduler tcp://127.0.0.1:1: the graph engine'):
        course.run_report(['ex4_braking'], 'graph', tmp_path, scheduler='tcp://127.0.0.1:1')
    with pytest.raises(ParameterError, match=r'^--jobs -1: must be >= 0'):
        course.run_report(['ex4_braking'], 'inprocess', tmp_path, jobs=-1)
    with pytest.raises(ParameterError, match=r"^--scheduler 'nope:': .*give tcp://HOST:PORT$"):
        course.run_report(['ex4_braking'], 'inprocess', tmp_path, scheduler='nope:')
    assert not any(tmp_path.iterdir())  # refused before any work
