"""Vehicle parameters: presets in the ROS ``--params-file`` format, validated in one place.

A preset is a YAML file ``/**: ros__parameters: {...}`` whose nested keys are the dotted ROS
parameter names every node declares (``chassis.mass``, ``front_tyre.model``,
``front_tyre.brush.c_p``, ...). :func:`vehicle_params` turns such a flat mapping into frozen
dataclasses, and every node and the in-process runner go through it.
"""

from __future__ import annotations

import dataclasses
import math
import re
import typing
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from .errors import ParameterError
from .physics.brush import BrushParams, BrushTyre
from .physics.chassis import ChassisParams
from .physics.linear_tyre import LinearTyre, LinearTyreParams
from .physics.magic_formula import MagicFormulaParams, MagicFormulaTyre
from .physics.step import VehicleModel
from .physics.wheel import Axle

TYRE_MODELS = ('brush', 'magic_formula', 'linear')
_OWNER = re.compile(r"^[A-Za-z_]\w*(?:\('[^']*'\))?\.(\w+) = ")


@dataclass(frozen=True)
class AxleParams:
    """One axle's tyre choice and wheel-spin parameters; only the chosen model's block is used."""

    model: str = 'brush'
    tyres: int = 1  # tyres on the axle: 1 (single track) or 2 (lateral load transfer)
    inertia: float = 2.0  # polar moment of inertia of one wheel I_p [kg m^2]
    rolling_resistance_offset: float = 0.0  # e [m]: resisting torque F_z e
    brush: BrushParams = field(default_factory=BrushParams)
    magic_formula: MagicFormulaParams = field(default_factory=MagicFormulaParams)
    linear: LinearTyreParams = field(
        default_factory=lambda: LinearTyreParams(c_alpha=100000.0, c_kappa=200000.0)
    )

    def __post_init__(self) -> None:
        if self.model not in TYRE_MODELS:
            raise ParameterError(
                f'tyre.model = {self.model!r}: must be one of {", ".join(TYRE_MODELS)}'
            )
        if self.tyres not in (1, 2):
            raise ParameterError(f'tyre.tyres = {self.tyres!r}: must be 1 or 2')
        if not (math.isfinite(self.inertia) and self.inertia > 0.0):
            raise ParameterError(f'tyre.inertia = {self.inertia!r}: must be a finite number > 0')
        e = self.rolling_resistance_offset
        if not (math.isfinite(e) and 0.0 <= e < 0.1):
            raise ParameterError(f'tyre.rolling_resistance_offset = {e!r}: must be in [0, 0.1) m')

    def build(self) -> Axle:
        """The axle object with its tyre model."""
        if self.model == 'brush':
            tyre: Any = BrushTyre(self.brush)
        elif self.model == 'magic_formula':
            tyre = MagicFormulaTyre(self.magic_formula)
        else:
            tyre = LinearTyre(self.linear)
        return Axle(tyre, self.tyres, self.inertia, self.rolling_resistance_offset)


@dataclass(frozen=True)
class VehicleParams:
    chassis: ChassisParams = field(default_factory=ChassisParams)
    front_tyre: AxleParams = field(default_factory=AxleParams)
    rear_tyre: AxleParams = field(default_factory=AxleParams)

    def build(self) -> VehicleModel:
        return VehicleModel(self.chassis, self.front_tyre.build(), self.rear_tyre.build())


class ParamSpec(typing.NamedTuple):
    name: str  # dotted ROS parameter name
    default: Any
    type: type


def param_specs(obj: Any = None, prefix: str = '') -> Iterator[ParamSpec]:
    """Every leaf parameter of a params dataclass instance: dotted name, default and type."""
    if obj is None:
        obj = VehicleParams()
    hints = typing.get_type_hints(type(obj))
    for f in dataclasses.fields(obj):
        name = f'{prefix}{f.name}'
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            yield from param_specs(value, f'{name}.')
        else:
            yield ParamSpec(name, value, hints[f.name])


def _coerce(value: Any, kind: type, name: str, source: str) -> Any:
    where = f'{source}: {name}' if source else name
    if kind is bool:
        if isinstance(value, bool):
            return value
        raise ParameterError(f'{where} = {value!r}: must be true or false')
    if kind is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ParameterError(f'{where} = {value!r}: must be an integer')
    if kind is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = float(value)
            if math.isfinite(value):
                return value
        raise ParameterError(f'{where} = {value!r}: must be a finite number')
    if kind is str:
        if isinstance(value, str):
            return value
        raise ParameterError(f'{where} = {value!r}: must be a string')
    return value


def _build(default: Any, flat: Mapping[str, Any], prefix: str, source: str) -> Any:
    """``default`` with the values named in ``flat`` replaced, validated by the dataclasses."""
    hints = typing.get_type_hints(type(default))
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(default):
        name = f'{prefix}{f.name}'
        value = getattr(default, f.name)
        if dataclasses.is_dataclass(value):
            kwargs[f.name] = _build(value, flat, f'{name}.', source)
        elif name in flat:
            kwargs[f.name] = _coerce(flat[name], hints[f.name], name, source)
    try:
        return dataclasses.replace(default, **kwargs)
    except ParameterError as err:
        # The dataclasses name a field by their own short owner ('brush.mu'); name the dotted
        # parameter instead ('rear_tyre.brush.mu').
        detail = _OWNER.sub(lambda m: f'{prefix}{m.group(1)} = ', str(err), count=1)
        raise ParameterError(f'{source}: {detail}' if source else detail) from err


def vehicle_params(flat: Mapping[str, Any], source: str = '') -> VehicleParams:
    """Validated parameters from dotted names; unknown names are an error naming the key."""
    known = {spec.name for spec in param_specs()}
    unknown = sorted(set(flat) - known)
    if unknown:
        where = f'{source}: ' if source else ''
        raise ParameterError(
            f'{where}unknown parameter {unknown[0]!r}; allowed: {", ".join(sorted(known))}'
        )
    return _build(VehicleParams(), flat, '', source)


def flatten(tree: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    """Nested mapping -> dotted names (how ROS reads nested keys of a params file)."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            out.update(flatten(value, f'{name}.'))
        else:
            out[name] = value
    return out


def preset_names() -> list[str]:
    """Names of the shipped vehicle presets."""
    folder = resources.files('vehicle_sim') / 'presets'
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith('.yaml'))


def resolve_preset(name_or_path: str | Path) -> Path:
    """A preset name (``ex4_car``) or a path to a params file -> its path."""
    path = Path(name_or_path)
    if path.suffix in ('.yaml', '.yml') or path.exists():
        if not path.is_file():
            raise ParameterError(f'{path}: no such vehicle parameter file')
        return path
    candidate = resources.files('vehicle_sim') / 'presets' / f'{name_or_path}.yaml'
    if not candidate.is_file():
        raise ParameterError(
            f'vehicle preset {str(name_or_path)!r} not found; available: '
            f'{", ".join(preset_names())} (or give a path to a params file)'
        )
    return Path(str(candidate))


def read_params_file(path: str | Path) -> dict[str, Any]:
    """The dotted parameters of a ROS params file (``/**`` and node sections merged)."""
    path = Path(path)
    try:
        tree = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ParameterError(f'{path}: cannot read parameter file: {err}') from err
    if not isinstance(tree, dict) or not tree:
        raise ParameterError(f'{path}: expected a mapping "/**: ros__parameters: {{...}}"')
    flat: dict[str, Any] = {}
    for node, section in tree.items():
        if not isinstance(section, dict) or not isinstance(section.get('ros__parameters'), dict):
            raise ParameterError(
                f'{path}: section {node!r} must contain a "ros__parameters" mapping'
            )
        flat.update(flatten(section['ros__parameters']))
    return flat


def load_vehicle(
    name_or_path: str | Path, overrides: Mapping[str, Any] | None = None
) -> VehicleParams:
    """Validated vehicle parameters from a preset name or params file, plus dotted overrides."""
    path = resolve_preset(name_or_path)
    flat = read_params_file(path)
    if overrides:
        flat.update(overrides)
    return vehicle_params(flat, str(path))
