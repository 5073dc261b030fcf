"""The figures of a run by name, without drawing (vehicle_sim/analysis/figure_specs.py)."""

from __future__ import annotations

import pytest

from vehicle_sim.analysis import figure_specs


def test_names_follow_the_columns() -> None:
    times = [spec.name for spec in figure_specs.FIGURES]
    full = {'u', 'v', 'x', 'y'}
    assert figure_specs.names([full]) == [*times, 'body_side_slip', 'path']
    assert figure_specs.names([full, {'u', 'v'}]) == [*times, 'body_side_slip']
    assert figure_specs.names([set()]) == times


def test_columns_of_each_figure() -> None:
    assert figure_specs.columns('tyre_forces') == (
        'fx_front', 'fx_rear', 'fy_front', 'fy_rear', 'mz_front', 'mz_rear'
    )  # fmt: skip
    assert figure_specs.columns('path') == ('x', 'y')
    assert figure_specs.columns('body_side_slip') == ('u', 'v')


@pytest.mark.parametrize('workers', [1, 2, 3, 5, 14])
def test_split_gives_every_figure_once_and_balances_the_cost(workers: int) -> None:
    names = figure_specs.names([{'u', 'v', 'x', 'y'}])
    shares = figure_specs.split(names, workers)
    assert len(shares) == workers
    assert sorted(n for share in shares for n in share) == sorted(names)
    for share in shares:  # each share in drawing order
        assert share == [n for n in names if n in share]
    loads = [sum(figure_specs.cost(n) for n in share) for share in shares]
    # greedy, costliest first: no worker carries more than the lightest plus one figure
    assert max(loads) - min(loads) <= max(figure_specs.cost(n) for n in names)
    assert figure_specs.split(names, workers) == shares  # deterministic
