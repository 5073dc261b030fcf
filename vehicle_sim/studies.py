"""Studies over the shipped scenarios: document 001 handling sweep, document 002 drag race.

Pure (no ROS): every run goes through the in-process runner (:mod:`vehicle_sim.runner`).
Speeds in m/s, yaw rates in rad/s, times in s, distances in m (odom-frame x).
"""

from __future__ import annotations

from collections.abc import Callable

from .analysis import metrics
from .analysis.timeseries import TimeSeries
from .errors import ParameterError
from .params import VehicleParams
from .physics.linear_bicycle import HandlingVehicle, steady_state_yaw_gain
from .runner import SimResult, simulate

Simulate = Callable[[str], SimResult]

HANDLING_SPEEDS = tuple(range(5, 55, 5))
"""Forward speeds [m/s] of document 001's model-1 step-steer tests."""

DRIVES = ('fwd', 'rwd')
SURFACES = ('dry', 'wet', 'ice')


def step_scenario_name(vehicle_number: int, u: int) -> str:
    """Shipped step-steer scenario of ``vehicle_number`` (1 or 2) at ``u`` [m/s]."""
    return f'handling_v{vehicle_number}_step_u{u:02d}'


def drag_scenario_name(drive: str, surface: str) -> str:
    """Shipped drag-race scenario, e.g. ``drag_fwd_wet``."""
    return f'drag_{drive}_{surface}'


def time_to_distance(result: SimResult, distance: float = 100.0) -> float | None:
    """First time [s] the run's x - x[0] reaches ``distance`` [m], interpolated; None if never."""
    ts = TimeSeries({name: result.column(name) for name in ('t', 'x')}, result.scenario.name)
    return metrics.time_to_distance(ts, distance)


def steady_state_yaw_rate(result: SimResult, window_s: float = 1.0) -> float:
    """Mean yaw rate r [rad/s] over the last ``window_s`` [s] of the run."""
    t = result.column('t')
    return metrics.steady_mean(t, result.column('r'), float(t[-1]), window_s)


def handling_vehicle(params: VehicleParams) -> HandlingVehicle:
    """The linear-bicycle parameters of a vehicle with linear tyres (axle stiffness = c_alpha
    times the tyre count), so the analytic result uses exactly the simulated numbers."""
    front, rear = params.front_tyre, params.rear_tyre
    if front.model != 'linear' or rear.model != 'linear':
        raise ParameterError(
            f'handling_vehicle: tyre models {front.model!r}/{rear.model!r}: both must be linear'
        )
    c = params.chassis
    return HandlingVehicle(
        m=c.mass,
        izz=c.izz,
        a=c.a,
        b=c.b,
        cf=front.linear.c_alpha * front.tyres,
        cr=rear.linear.c_alpha * rear.tyres,
        h=c.h,
        track=c.track,
    )


def handling_sweep(
    vehicle_number: int, run: Simulate = simulate
) -> list[tuple[float, float, float]]:
    """(u [m/s], simulated steady r [rad/s], analytic u/(L + K u^2) * delta [rad/s]) for the ten
    shipped step-steer scenarios of vehicle 1 or 2; delta is the scenario's final steer."""
    if vehicle_number not in (1, 2):
        raise ParameterError(
            f'handling_sweep: vehicle_number = {vehicle_number!r}: must be 1 or 2'
        )
    rows = []
    for u in HANDLING_SPEEDS:
        result = run(step_scenario_name(vehicle_number, u))
        speed = result.scenario.initial_u
        delta = float(result.column('steering_angle')[-1])
        gain = steady_state_yaw_gain(handling_vehicle(result.vehicle), speed)
        rows.append((speed, steady_state_yaw_rate(result), gain * delta))
    return rows


def drag_race_table(run: Simulate = simulate) -> dict[tuple[str, str], float | None]:
    """Time [s] to 100 m of each shipped drag race, keyed (drive, surface), e.g. ('fwd', 'dry');
    None if the run never reaches 100 m."""
    return {
        (drive, surface): time_to_distance(run(drag_scenario_name(drive, surface)))
        for drive in DRIVES
        for surface in SURFACES
    }
