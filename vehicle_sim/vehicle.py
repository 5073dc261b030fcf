"""What a run takes of a vehicle beyond its parameters: the vehicle the nodes build from a preset
or params file, its wheelbase and its one friction coefficient. Lengths in m, mu [-].
"""

from __future__ import annotations

from vehicle_sim.params import (
    EXTENDS,
    VehicleParams,
    param_specs,
    preset_values,
    read_params_file,
    resolve_preset,
    vehicle_params,
)


def node_vehicle(name_or_path: str) -> VehicleParams:
    """The vehicle the nodes build from a preset or params file (as ``--params-file``): its
    vehicle parameters over those of the preset it ``extends``, over the defaults."""
    path = resolve_preset(name_or_path)
    values = read_params_file(path)
    extends = values.pop(EXTENDS, '')
    flat = preset_values(extends, str(path)) if extends else {}
    known = {spec.name for spec in param_specs()}
    flat.update((k, v) for k, v in values.items() if k in known)  # the nodes ignore the rest
    return vehicle_params(flat, str(path))


def wheelbase(vehicle: VehicleParams) -> float:
    """L = a + b [m]."""
    return vehicle.chassis.a + vehicle.chassis.b


def friction(vehicle: VehicleParams) -> float | None:
    """One mu (each tyre model's peak |F| / Fz) for the saturation test; None when the axles
    differ or have no friction limit (then: the force peak)."""
    front, rear = vehicle.front_tyre.peak_friction, vehicle.rear_tyre.peak_friction
    return front if front == rear else None
