from __future__ import annotations

from pathlib import Path

import pytest

from sweep.conftest import write_spec
from vehicle_sim import runner
from vehicle_sim.analysis import runs
from vehicle_sim.manoeuvres import summary
from vehicle_sim.sweep import measure
from vehicle_sim.sweep.cases import build
from vehicle_sim.sweep.spec import load_spec


@pytest.mark.parametrize('scenario', ['short.yaml', 'sine_with_dwell_v1'])
def test_the_rows_are_what_analyse_prints_of_the_runs_csv(tmp_path: Path, scenario: str) -> None:
    """The same names, in the same order, and the same values as `analyse` of the run's CSV
    (written round-trip exact, with its run record: the numbers are the same bits)."""
    body = {'grid': {'duration': [1.2 if scenario == 'short.yaml' else 6.0]}}
    spec = load_spec(write_spec(tmp_path, {**body, 'scenario': scenario}))
    built = build(spec.base, spec.cases()[0])
    result = runner.run(built.scenario, built.vehicle)
    rows = measure.of_result(result, built.run_info)
    csv = tmp_path / 'run.csv'
    result.to_csv(csv)
    built.run_info.write_sidecar(csv)
    analysed = runs.analyse(csv, plot=False, warn=lambda text: None)
    shown = summary.printed(analysed.series, analysed.run, analysed.reference.wheelbase,
                            analysed.metrics)  # fmt: skip
    expected = [(n, v) for n, v, _ in shown.metrics + shown.manoeuvre]
    assert [(n, v) for n, v, _ in rows] == expected
    if scenario != 'short.yaml':  # a manoeuvre's own rows are there too
        assert 'sine_dwell_ratio_1_0s' in [n for n, _, _ in rows]
