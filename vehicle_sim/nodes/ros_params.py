"""Declaring and reading ROS parameters: descriptors, defaults, one validation path."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node

from ..errors import ParameterError
from ..params import VehicleParams, param_specs, vehicle_params


def declare(node: Node, specs: Mapping[str, tuple[Any, str]]) -> dict[str, Any]:
    """Declare node parameters ``name -> (default, description)``; return their values."""
    values = {}
    for name, (default, description) in specs.items():
        node.declare_parameter(
            name, default, ParameterDescriptor(description=description, read_only=True)
        )
        values[name] = node.get_parameter(name).value
    return values


def declare_vehicle(
    node: Node, prefixes: tuple[str, ...], overrides: Mapping[str, Any] | None = None
) -> VehicleParams:
    """Declare the vehicle parameters under ``prefixes``, apply ``overrides``, validate."""
    flat: dict[str, Any] = {}
    for spec in param_specs():
        if not spec.name.startswith(prefixes):
            continue
        node.declare_parameter(
            spec.name,
            spec.default,
            ParameterDescriptor(
                description=f'vehicle parameter ({spec.type.__name__}); see the presets',
                read_only=True,
                dynamic_typing=True,
            ),
        )
        flat[spec.name] = node.get_parameter(spec.name).value
    flat.update(overrides or {})
    return vehicle_params(flat, f'node {node.get_name()}')


def check(name: str, value: Any, ok: bool, allowed: str) -> None:
    """Raise ParameterError for parameter ``name`` unless ``ok``."""
    if not ok:
        raise ParameterError(f'parameter {name} = {value!r}: must be {allowed}')
