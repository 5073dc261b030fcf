"""The wheelbase and mu an analysis uses: given, recorded or the default."""

from __future__ import annotations

import pytest

from vehicle_sim.analysis.reference import reference
from vehicle_sim.params import load_vehicle
from vehicle_sim.run_info import RunInfo


@pytest.mark.parametrize(
    ('flags', 'expected'),
    [
        ((None, None), (2.2, 1.0, 'L = 2.2 m, mu = 1 from the recorded vehicle')),
        ((3.0, None), (3.0, 1.0, 'mu = 1 from the recorded vehicle')),
        ((3.0, 0.5), (3.0, 0.5, '')),
    ],
)
def test_reference_takes_the_recorded_vehicle_unless_given(
    flags: tuple[float | None, float | None], expected: tuple[float, float, str]
) -> None:
    info = RunInfo.of(None, load_vehicle('handling_vehicle2'))
    ref = reference(info, *flags)
    assert (ref.wheelbase, ref.mu, ref.note) == pytest.approx(expected)


def test_reference_without_a_vehicle_says_it_used_the_default() -> None:
    ref = reference(None)
    assert (ref.wheelbase, ref.mu) == (3.0, None)
    assert 'wheelbase L = 3 m (the default)' in ref.note
    assert reference(None, 2.5, 1.0) == (2.5, 1.0, '')
