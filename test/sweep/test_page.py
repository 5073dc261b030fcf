from __future__ import annotations

from pathlib import Path

from sweep.conftest import write_spec
from vehicle_sim.sweep import figures, page, table
from vehicle_sim.sweep.engines import FAILED, OK
from vehicle_sim.sweep.spec import load_spec


def _row(i: int, mass: float, mu: float, y: float | None, status: str = OK) -> dict[str, object]:
    return {'case_id': i, 'mass': mass, 'mu': mu, 'status': status, 'y': y}


def test_a_line_per_value_of_the_second_key_through_the_means() -> None:
    rows = [
        _row(0, 1.0, 0.8, 10.0), _row(1, 1.0, 0.8, 20.0), _row(2, 2.0, 0.8, 30.0),
        _row(3, 1.0, 1.0, 5.0), _row(4, 2.0, 1.0, float('nan')), _row(5, 2.0, 1.0, 99.0, FAILED),
        _row(6, 3.0, 1.0, None),
    ]  # fmt: skip
    assert figures.lines(rows, 'mass', 'y', 'mu') == {
        0.8: ([1.0, 2.0], [15.0, 30.0]),  # the mean of the two at mass 1
        1.0: ([1.0], [5.0]),  # NaN, null and the failed case left out
    }
    assert figures.lines(rows, 'mu', 'y', None) == {None: ([0.8, 1.0], [20.0, 5.0])}


def test_only_numbers_and_flags_are_plotted() -> None:
    assert page.numeric([1.0, None, True])
    assert not page.numeric(['understeer', None])
    assert not page.numeric([None, None])


def test_the_page_has_a_figure_per_numeric_key_and_the_failed_cases(tmp_path: Path) -> None:
    grid = {'chassis.mass': [1200.0, 1400.0], 'front_tyre.model': ['brush', 'linear']}
    spec = load_spec(write_spec(tmp_path, {'grid': grid}))
    rows = [
        {'case_id': 0, 'case_key': 'k', 'chassis.mass': 1200.0, 'front_tyre.model': 'brush',
         'status': OK, 'error': '', 'yaw_gain': 6.0, 'steer_verdict': 'neutral'},
        {'case_id': 1, 'case_key': 'k', 'chassis.mass': 1400.0, 'front_tyre.model': 'brush',
         'status': FAILED, 'error': 'mass <too> big'},
    ]  # fmt: skip
    text = page.render(table.to_table(rows, spec.keys), spec)
    assert text.count('<img ') == 1  # chassis.mass; a model name is no axis
    assert '<h2>Against chassis.mass</h2>' in text
    assert '<td>1</td><td>failed</td><td>mass &lt;too&gt; big</td>' in text
    assert '2 cases, 1 ok, 1 failed' in text
