"""The ISO 3888-2 double lane change entry-speed sweep: each vehicle at each entry speed on lanes
laid out for its width, run in-process and measured, per driver (:data:`DRIVERS`: pure pursuit
and the optimal preview driver), the highest passing speed refined by bisection and set beside
the physics bound (:mod:`.dlc_bound`). Speeds in km/h, widths in m.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..control.spec import STEERING_TYPES, ControllerSpec, PathSpec
from ..control.speed import SpeedProfile
from ..errors import OutputError, ScenarioError
from ..manoeuvres.lane_change import (
    GATE_NAMES,
    LaneChange,
    scenario_track_path,
    track_lane_change,
    track_of_path,
)
from ..params import VehicleParams, load_vehicle
from ..runner import run as run_scenario
from ..scenario import Scenario, load_scenario
from .dlc_defaults import DLC_SCENARIO as DLC_SCENARIO
from .dlc_defaults import DLC_VEHICLES as DLC_VEHICLES
from .dlc_defaults import DRIVERS as DRIVERS

DRIVER_SCENARIOS = {'pursuit': DLC_SCENARIO, 'preview': 'iso3888_double_lane_change_preview'}
"""Each driver's steering controller as shipped: the one of its scenario."""
DRIVER_TYPES = {'pursuit': 'path_follower', 'preview': 'preview_driver'}
DLC_SPEEDS_KMH = tuple(float(s) for s in range(60, 101, 5))
TYRE_WIDTH_M = 0.2
"""Vehicle width = track + one tyre width (0.1 m outside each wheel centre): an assumption, the
presets give the track only; it makes the 1.8 m the shipped DLC assumes for the exercise car."""
DLC_RUN_OUT_M = 30.0  # driven past the track's end [m]
MapRuns = Callable[[Callable[[Any], Any], Sequence[Any]], Iterable[Any]]
"""``map_runs(work, items)``: ``work(item)`` of every item in the items' order (``map``, or the
sweep engine's ordered map: :func:`vehicle_sim.sweep.cluster.ordered_mapper`)."""


@dataclass(frozen=True)
class DlcPoint:
    """One run of the entry-speed sweep: vehicle preset, entry speed [km/h], vehicle and lane
    design width [m] and the run's metrics."""

    vehicle: str
    speed_kmh: float
    width: float
    result: LaneChange
    driver: str = 'pursuit'


def vehicle_width(params: VehicleParams) -> float:
    """The width [m] the ISO 3888-2 lanes are laid out for: ``chassis.track`` + the tyre."""
    return params.chassis.track + TYRE_WIDTH_M


def dlc_scenario(base: Scenario, vehicle: str, speed_kmh: float) -> Scenario:
    """``base`` (a double lane change) for ``vehicle`` (preset or params file, its speed free)
    entered at ``speed_kmh``: lanes for the vehicle's width, target speed = entry speed (and
    the line's ``plan_speed``, if it plans for body slip), long enough to run
    :data:`DLC_RUN_OUT_M` past the track.

    Args:
        base: The double lane change scenario.
        vehicle: Preset or params file.
        speed_kmh: Entry speed [km/h].

    Returns:
        The scenario of that run."""
    base_path = _track_path(base)
    track = track_of_path(base_path)
    parameters = {**base.parameters, 'chassis.constant_speed': False}
    width = vehicle_width(load_vehicle(vehicle, parameters))
    u = speed_kmh / 3.6
    values = {**dict(base_path.values), 'vehicle_width': width}
    if values.get('plan_speed', 0.0) > 0.0:  # a line planned for the body slip: at this speed
        values['plan_speed'] = u
    path = PathSpec('iso3888_2', tuple(values.items()))
    controllers = tuple(_at_speed(spec, path, u) for spec in base.controllers)
    duration = math.ceil(100.0 * (track.end + DLC_RUN_OUT_M) / u) / 100.0
    return replace(
        base,
        vehicle=vehicle,
        parameters=parameters,
        initial_u=u,
        controllers=controllers,
        duration=duration,
    )


def _track_path(scenario: Scenario) -> PathSpec:
    """The scenario's ISO 3888-2 path; ScenarioError if it has none."""
    path = scenario_track_path(scenario)
    if path is None:
        raise ScenarioError(f'{scenario.source}: no path follower on an iso3888_2 path')
    return path


def _at_speed(spec: ControllerSpec, path: PathSpec, u: float) -> ControllerSpec:
    """The path follower on ``path``, the speed controller holding ``u`` [m/s]."""
    if spec.path is not None:
        return replace(spec, path=path)
    if spec.profile is not None:
        return replace(spec, profile=SpeedProfile.constant(u))
    return spec


def driver_of(scenario: Scenario) -> str:
    """The :data:`DRIVERS` entry whose law steers ``scenario`` ('pursuit' if none)."""
    types = {spec.type for spec in scenario.controllers}
    return next((d for d, t in DRIVER_TYPES.items() if t in types), 'pursuit')


def with_driver(base: Scenario, driver: str) -> Scenario:
    """``base`` steered by ``driver``: its own steering controller if of that driver's type,
    else the one of the driver's shipped scenario (:data:`DRIVER_SCENARIOS`: its law, gains,
    line and margin) on ``base``'s track (vehicle width and start).

    Args:
        base: A double lane change scenario.
        driver: One of :data:`DRIVERS`.

    Returns:
        The scenario with that driver."""
    if driver_of(base) == driver:
        return base
    track = dict(_track_path(base).values)
    shipped = load_scenario(DRIVER_SCENARIOS[driver])
    steer = next(c for c in shipped.controllers if c.type == DRIVER_TYPES[driver])
    assert steer.path is not None
    values = {**dict(steer.path.values), **{k: track[k] for k in ('vehicle_width', 'start')}}
    steer = replace(steer, path=PathSpec('iso3888_2', tuple(values.items())))
    controllers = [steer if c.type in STEERING_TYPES else c for c in base.controllers]
    return replace(base, controllers=tuple(controllers))


def dlc_point(scenario: Scenario) -> DlcPoint:
    """Run a double lane change in-process and measure it (body: the axles, a ahead and b
    behind the CG, the lane design width wide)."""
    path = _track_path(scenario)
    result = run_scenario(scenario)
    chassis = result.vehicle.chassis
    metrics = track_lane_change(result.columns, path, chassis.a, chassis.b, result.vehicle)
    speed_kmh = round(scenario.initial_u * 3.6, 6)  # 60.0 km/h back, not 60.00000000000001
    width = track_of_path(path).width
    return DlcPoint(scenario.vehicle, speed_kmh, width, metrics, driver_of(scenario))


def dlc_sweep(
    vehicles: Sequence[str] = DLC_VEHICLES,
    speeds_kmh: Sequence[float] = DLC_SPEEDS_KMH,
    scenario: str = DLC_SCENARIO,
    drivers: Sequence[str] = DRIVERS,
    *,
    map_runs: MapRuns = map,
) -> list[DlcPoint]:
    """The double lane change of ``scenario`` for each vehicle, driver and entry speed [km/h].

    Args:
        vehicles: Presets or params files.
        speeds_kmh: Entry speeds [km/h].
        scenario: The double lane change scenario (name or file).
        drivers: :data:`DRIVERS` entries (:func:`with_driver`).
        map_runs: Runs :func:`dlc_point` of each run's scenario, in order (:data:`MapRuns`).

    Returns:
        One point per vehicle, driver and speed (in that order)."""
    base = dlc_base(scenario)
    bases = [with_driver(base, d) for d in drivers]
    runs = [dlc_scenario(b, v, s) for v in vehicles for b in bases for s in speeds_kmh]
    return list(map_runs(dlc_point, runs))


def dlc_base(scenario: str) -> Scenario:
    """The double lane change scenario ``scenario`` (name or file), loaded and checked before
    any run; ScenarioError if it is none (no path follower on an ISO 3888-2 path)."""
    base = load_scenario(scenario)
    _track_path(base)
    return base


def highest_passing_speed(
    points: Sequence[DlcPoint], vehicle: str, driver: str | None = None
) -> float | None:
    """The highest entry speed [km/h] at which ``vehicle`` passed (with ``driver``; None: any);
    None if it passed none.

    Args:
        points: The sweep's runs.
        vehicle: Preset or params file.
        driver: One of :data:`DRIVERS` (None: any).

    Returns:
        The speed [km/h], or None."""
    passed = [
        p.speed_kmh
        for p in points
        if p.vehicle == vehicle and p.result.passed and driver in (None, p.driver)
    ]
    return max(passed, default=None)


def refined_passing_speed(
    base: Scenario, points: Sequence[DlcPoint], vehicle: str, driver: str, resolution: float
) -> float | None:
    """The highest passing speed [km/h] of the sweep ``points``, refined by bisection between it
    and the next faster swept speed (when that one failed) to ``resolution`` [km/h]: the
    fastest pass found (None if the sweep passed none).

    Args:
        base: The sweep's double lane change scenario.
        points: The sweep's runs.
        vehicle: Preset or params file.
        driver: One of :data:`DRIVERS`.
        resolution: Bisect until the pass and the fail are this close [km/h].

    Returns:
        The refined highest passing speed [km/h]."""
    low = highest_passing_speed(points, vehicle, driver)
    mine = [p for p in points if p.vehicle == vehicle and p.driver == driver]
    faster = [p.speed_kmh for p in mine if low is not None and p.speed_kmh > low]
    if low is None or not faster:
        return low
    high = min(faster)
    steered = with_driver(base, driver)
    while high - low > resolution:
        mid = round(0.5 * (low + high), 6)
        if dlc_point(dlc_scenario(steered, vehicle, mid)).result.passed:
            low = mid
        else:
            high = mid
    return low


DLC_COLUMNS = (
    'vehicle',
    'driver',
    'width_m',
    'speed_kmh',
    'passed',
    'cones_hit',
    'peak_ay_mps2',
    'peak_r_radps',
    'peak_beta_deg',
    'max_path_deviation_m',
    'clearance_m',
)


def dlc_row(point: DlcPoint) -> tuple[str | float | bool, ...]:
    """The :data:`DLC_COLUMNS` of one run (cones hit: the gates' names, '-' for none)."""
    r = point.result
    hit = ' '.join(GATE_NAMES[i] for i in r.gates_hit) or '-'
    deviation = math.nan if r.max_path_deviation is None else r.max_path_deviation
    return (
        point.vehicle,
        point.driver,
        point.width,
        point.speed_kmh,
        r.passed,
        hit,
        r.peak_lateral_acceleration,
        r.peak_yaw_rate,
        math.degrees(r.peak_body_slip),
        deviation,
        r.clearance,
    )


def write_dlc_csv(path: str | Path, points: Sequence[DlcPoint]) -> None:
    """The sweep as CSV: a :data:`DLC_COLUMNS` header, one row per run (floats as repr)."""
    try:
        with Path(path).open('w', newline='') as fh:
            writer = csv.writer(fh)
            writer.writerow(DLC_COLUMNS)
            writer.writerows(dlc_row(p) for p in points)
    except OSError as err:
        raise OutputError(f'{path}: cannot write the sweep CSV: {err.strerror}') from err
