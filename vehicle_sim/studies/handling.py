"""Document 001's handling sweep: the shipped step-steer runs of vehicles 1 and 2 against the
linear bicycle's steady yaw rate. Speeds in m/s, yaw rates in rad/s.
"""

from __future__ import annotations

from ..errors import ParameterError
from ..params import VehicleParams
from ..physics.linear_bicycle import HandlingVehicle, steady_state_yaw_gain
from ..runner import simulate
from .results import Simulate, steady_state_yaw_rate

HANDLING_SPEEDS = tuple(range(5, 55, 5))
"""Forward speeds [m/s] of document 001's model-1 step-steer tests."""


def step_scenario_name(vehicle_number: int, u: int) -> str:
    """Shipped step-steer scenario of ``vehicle_number`` (1 or 2) at ``u`` [m/s]."""
    return f'handling_v{vehicle_number}_step_u{u:02d}'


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
