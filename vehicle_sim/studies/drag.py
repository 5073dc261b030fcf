"""Document 002's drag race: time to 100 m of each shipped drive and surface. Times in s."""

from __future__ import annotations

from ..runner import simulate
from .results import Simulate, time_to_distance

DRIVES = ('fwd', 'rwd')
SURFACES = ('dry', 'wet', 'ice')


def drag_scenario_name(drive: str, surface: str) -> str:
    """Shipped drag-race scenario, e.g. ``drag_fwd_wet``."""
    return f'drag_{drive}_{surface}'


def drag_race_table(run: Simulate = simulate) -> dict[tuple[str, str], float | None]:
    """Time [s] to 100 m of each shipped drag race, keyed (drive, surface), e.g. ('fwd', 'dry');
    None if the run never reaches 100 m."""
    return {
        (drive, surface): time_to_distance(run(drag_scenario_name(drive, surface)))
        for drive in DRIVES
        for surface in SURFACES
    }
