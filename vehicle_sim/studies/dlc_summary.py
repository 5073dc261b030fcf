"""The entry-speed sweep's summary per vehicle: the physics bound (:mod:`.dlc_bound`) beside
each driver's highest passing speed (refined, :func:`.dlc_sweep.refined_passing_speed`) and its
ratio to the bound. Speeds in km/h, kappa in 1/m.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..params import load_vehicle
from ..scenario import Scenario, load_scenario
from .dlc_bound import dlc_bound
from .dlc_sweep import (
    DlcPoint,
    MapRuns,
    highest_passing_speed,
    refined_passing_speed,
    vehicle_width,
)

SummaryRow = tuple[str | float | None, ...]
Refinement = tuple[Scenario, tuple[DlcPoint, ...], str, str, float]
"""One bisection: (base scenario, the sweep's runs of the vehicle and driver, vehicle, driver,
resolution [km/h])."""


def summary_columns(drivers: Sequence[str]) -> list[str]:
    """The summary's header: the vehicle, mu, kappa_max, the bound (with body slip) and the
    no-slip bound, then per driver its highest passing speed and the ratio to the bound."""
    columns = ['vehicle', 'mu', 'kappa_max_1pm', 'bound_kmh', 'no_slip_kmh']
    for driver in drivers:
        columns += [f'{driver}_kmh', f'{driver}_ratio']
    return columns


def summary(
    scenario: str,
    points: Sequence[DlcPoint],
    vehicles: Sequence[str],
    drivers: Sequence[str],
    *,
    refine: float,
    map_runs: MapRuns = map,
) -> list[SummaryRow]:
    """One row of :func:`summary_columns` per vehicle (None: no pass, no friction limit).

    Args:
        scenario: The sweep's double lane change scenario (name or file).
        points: The sweep's runs.
        vehicles: Presets or params files.
        drivers: The drivers swept.
        refine: Bisection resolution [km/h] (0: the sweep's speeds only).
        map_runs: Runs each vehicle's and driver's bisection (:func:`refined`) as one task,
            in order.

    Returns:
        The rows."""
    base = load_scenario(scenario)
    pairs = [(v, d) for v in vehicles for d in drivers]
    if refine > 0.0:
        searches = [(base, _runs_of(points, v, d), v, d, refine) for v, d in pairs]
        best = dict(zip(pairs, map_runs(refined, searches), strict=True))
    else:
        best = {(v, d): highest_passing_speed(points, v, d) for v, d in pairs}
    rows: list[SummaryRow] = []
    for vehicle in vehicles:
        params = load_vehicle(vehicle, {**base.parameters, 'chassis.constant_speed': False})
        bound = dlc_bound(params, vehicle_width(params))
        row: list[str | float | None] = [vehicle, bound.mu, bound.kappa_max, bound.speed_kmh]
        row.append(bound.no_slip_kmh)
        for driver in drivers:
            speed = best[vehicle, driver]
            ratio = None if speed is None or bound.speed_kmh is None else speed / bound.speed_kmh
            row += [speed, ratio]
        rows.append(tuple(row))
    return rows


def _runs_of(points: Sequence[DlcPoint], vehicle: str, driver: str) -> tuple[DlcPoint, ...]:
    return tuple(p for p in points if p.vehicle == vehicle and p.driver == driver)


def refined(search: Refinement) -> float | None:
    """The highest passing speed [km/h] of one :data:`Refinement` (a module-level function of
    picklable values: a Dask task runs it)."""
    base, points, vehicle, driver, resolution = search
    return refined_passing_speed(base, points, vehicle, driver, resolution)
