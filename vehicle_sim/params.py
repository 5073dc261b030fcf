"""Vehicle parameters: presets in the ROS ``--params-file`` format, validated in one place.

A preset is a YAML file ``/**: ros__parameters: {...}`` whose nested keys are the dotted ROS
parameter names every node declares (``chassis.mass``, ``front_tyre.model``,
``front_tyre.brush.c_p``, ...). :func:`vehicle_params` turns such a flat mapping into frozen
dataclasses, and every node and the in-process runner go through it.

A user's params file either names every parameter or names the shipped preset it extends with
``extends: <preset>`` under ``ros__parameters`` (a string parameter the nodes also read, so the
file works with ``ros2 run ... --params-file`` as well); its values replace the preset's. The
shipped presets take the dataclass defaults below for what they do not name.
"""

from __future__ import annotations

import dataclasses
import math
import re
import sys
import typing
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, Literal

from .catalogue import preset_folder
from .catalogue import preset_names as preset_names
from .errors import ParameterError, shown
from .input_files import regular_file
from .physics.chassis import ChassisParams
from .physics.step import VehicleModel
from .physics.tyre_models import TYRE_MODELS
from .physics.wheel import Axle
from .yaml_file import read_yaml

EXTENDS = 'extends'  # params-file key: the preset a vehicle file extends
_OWNER = re.compile(r"^[A-Za-z_]\w*(?:\('[^']*'\))?\.(\w+) = ")
# Field metadata key: the field is a mapping of named parameter blocks, each a dataclass whose
# parameters are named ``<prefix><block name>.<field>`` (the field's own name is left out).
BLOCKS = 'vehicle_sim.blocks'

TyreModelName = str
"""A key of :data:`TYRE_MODELS`. Not a Literal: the set is open by design (one registration
line adds a model), and the registry is its one definition."""


def _tyre_blocks() -> Mapping[str, Any]:
    """Default parameter block of every registered tyre model, by model name."""
    for name in TYRE_MODELS:
        if hasattr(AxleParams, name) or name == 'blocks':
            raise ValueError(f'tyre model name {name!r} is taken by AxleParams.{name}')
    return MappingProxyType({name: spec.params() for name, spec in TYRE_MODELS.items()})


@dataclass(frozen=True)
class AxleParams:
    """One axle's tyre choice and wheel-spin parameters; only the chosen model's block is used.

    ``blocks`` holds one parameter block per registered tyre model
    (:mod:`vehicle_sim.physics.tyre_models`), the parameters ``<axle>.<model>.<field>``;
    ``axle.brush`` reads the block of model ``brush``.
    """

    model: TyreModelName = 'brush'
    tyres: int = 1  # tyres on the axle: 1 (single track) or 2 (lateral load transfer)
    inertia: float = 2.0  # polar moment of inertia of one wheel I_p [kg m^2]
    rolling_resistance_offset: float = 0.0  # e [m]: resisting torque F_z e
    blocks: Mapping[str, Any] = field(
        default_factory=_tyre_blocks, hash=False, metadata={BLOCKS: True}
    )

    def __post_init__(self) -> None:
        if self.model not in TYRE_MODELS:
            raise ParameterError(
                f'tyre.model = {shown(self.model)}: must be one of {", ".join(TYRE_MODELS)}'
            )
        spec = TYRE_MODELS[self.model]
        if not isinstance(self.blocks.get(self.model), spec.params):
            raise ParameterError(
                f'tyre.{self.model} = {self.blocks.get(self.model)!r}: must be a '
                f'{spec.params.__name__}'
            )
        if not isinstance(self.blocks, MappingProxyType):
            object.__setattr__(self, 'blocks', MappingProxyType(dict(self.blocks)))
        if self.tyres not in (1, 2):
            raise ParameterError(f'tyre.tyres = {shown(self.tyres)}: must be 1 or 2')
        if not (math.isfinite(self.inertia) and self.inertia > 0.0):
            raise ParameterError(f'tyre.inertia = {self.inertia!r}: must be a finite number > 0')
        e = self.rolling_resistance_offset
        if not (math.isfinite(e) and 0.0 <= e < 0.1):
            raise ParameterError(f'tyre.rolling_resistance_offset = {e!r}: must be in [0, 0.1) m')

    def __getattr__(self, name: str) -> Any:
        # Only called for what is not an attribute: a block by its model's name.
        blocks = self.__dict__.get('blocks', {})
        if name in blocks:
            return blocks[name]
        raise AttributeError(f'{type(self).__name__!r} object has no attribute {name!r}')

    @property
    def tyre_params(self) -> Any:
        """The parameter block of the chosen model."""
        return self.blocks[self.model]

    @property
    def peak_friction(self) -> float | None:
        """Peak |F| / Fz [-] of the chosen model; None when it has no friction limit."""
        return TYRE_MODELS[self.model].friction(self.tyre_params)

    def build(self) -> Axle:
        """The axle object with its tyre model (resolved here, once, not per step)."""
        tyre = TYRE_MODELS[self.model].build(self.tyre_params)
        return Axle(tyre, self.tyres, self.inertia, self.rolling_resistance_offset)


@dataclass(frozen=True)
class VehicleParams:
    """Every parameter of a vehicle: chassis and one tyre block per axle."""

    chassis: ChassisParams = field(default_factory=ChassisParams)
    front_tyre: AxleParams = field(default_factory=AxleParams)
    rear_tyre: AxleParams = field(default_factory=AxleParams)

    def build(self) -> VehicleModel:
        """The vehicle the physics steps (tyre objects built once)."""
        return VehicleModel(self.chassis, self.front_tyre.build(), self.rear_tyre.build())


class ParamSpec(typing.NamedTuple):
    """One leaf parameter: dotted name, default value and its type."""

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
        if f.metadata.get(BLOCKS):
            for key, block in value.items():
                yield from param_specs(block, f'{prefix}{key}.')
        elif dataclasses.is_dataclass(value):
            yield from param_specs(value, f'{name}.')
        else:
            yield ParamSpec(name, value, _leaf_type(hints[f.name]))


def _leaf_type(hint: Any) -> type:
    """The type a parameter's value has: a Literal's values' type (str for the model names)."""
    if typing.get_origin(hint) is Literal:
        return type(typing.get_args(hint)[0])
    kind: type = hint
    return kind


def _coerce(value: Any, kind: type, name: str, source: str) -> Any:
    where = f'{source}: {name}' if source else name
    if kind is bool:
        if isinstance(value, bool):
            return value
        raise ParameterError(f'{where} = {shown(value)}: must be true or false')
    if kind is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ParameterError(f'{where} = {shown(value)}: must be an integer')
    if kind is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            try:
                number = float(value)
            except OverflowError:  # an integer of over 308 digits
                number = math.inf
            if math.isfinite(number):
                return number
        raise ParameterError(
            f'{where} = {shown(value)}: must be a finite number, within +-{sys.float_info.max:g}'
        )
    if kind is str:
        if isinstance(value, str):
            return value
        raise ParameterError(f'{where} = {shown(value)}: must be a string')
    return value


def _build(default: Any, flat: Mapping[str, Any], prefix: str, source: str) -> Any:
    """``default`` with the values named in ``flat`` replaced, validated by the dataclasses."""
    hints = typing.get_type_hints(type(default))
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(default):
        name = f'{prefix}{f.name}'
        value = getattr(default, f.name)
        if f.metadata.get(BLOCKS):
            kwargs[f.name] = MappingProxyType(
                {
                    key: _build(block, flat, f'{prefix}{key}.', source)
                    for key, block in value.items()
                }
            )
        elif dataclasses.is_dataclass(value):
            kwargs[f.name] = _build(value, flat, f'{name}.', source)
        elif name in flat:
            kwargs[f.name] = _coerce(flat[name], _leaf_type(hints[f.name]), name, source)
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
    unknown = sorted(set(flat) - known, key=str)  # a YAML key need not be a string
    if unknown:
        where = f'{source}: ' if source else ''
        raise ParameterError(
            f'{where}unknown parameter {shown(unknown[0])}; allowed: {", ".join(sorted(known))}'
        )
    params: VehicleParams = _build(VehicleParams(), flat, '', source)
    return params


def flatten(
    tree: Mapping[str, Any], prefix: str = '', out: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Nested mapping -> dotted names (how ROS reads nested keys of a params file), added to
    ``out``; a name given twice (``chassis: {mass: ..}`` and ``chassis.mass``) is an error.

    Args:
        tree: The nested mapping.
        prefix: Prefix of the names.
        out: Mapping the names are added to (None: a new one).

    Returns:
        The dotted names and values.

    Raises:
        ParameterError: A name given twice."""
    out = {} if out is None else out
    for key, value in tree.items():
        name = f'{prefix}{key}'
        if isinstance(value, Mapping):
            flatten(value, f'{name}.', out)
        elif name in out:
            raise ParameterError(
                f'parameter {name} given twice ({shown(out[name])} and {shown(value)})'
            )
        else:
            out[name] = value
    return out


def resolve_preset(name_or_path: str | Path) -> Path:
    """A preset name (``ex4_car``) or a path to a params file -> its path."""
    path = Path(name_or_path)
    if path.suffix in ('.yaml', '.yml') or path.exists():
        return regular_file(path, ParameterError, 'vehicle parameter file')
    candidate = preset_folder() / f'{name_or_path}.yaml'
    if not candidate.is_file():
        raise ParameterError(
            f'vehicle preset {str(name_or_path)!r} not found; available: '
            f'{", ".join(preset_names())} (or give a path to a params file)'
        )
    return candidate


def read_params_file(path: str | Path) -> dict[str, Any]:
    """The dotted parameters of a ROS params file (``/**`` and node sections merged)."""
    path = Path(path)
    tree = read_yaml(path, ParameterError, 'parameter file')
    if not isinstance(tree, dict) or not tree:
        raise ParameterError(f'{path}: expected a mapping "/**: ros__parameters: {{...}}"')
    flat: dict[str, Any] = {}
    for node, section in tree.items():
        if not isinstance(section, dict) or not isinstance(section.get('ros__parameters'), dict):
            raise ParameterError(
                f'{path}: section {shown(node)} must contain a "ros__parameters" mapping'
            )
        try:
            flatten(section['ros__parameters'], out=flat)
        except ParameterError as err:
            raise ParameterError(f'{path}: {err}') from err
    return flat


def _extended_preset(name: Any, source: str) -> Path:
    """The file of the preset ``extends: name`` names in ``source``."""
    if not isinstance(name, str) or name not in preset_names():
        where = f'{source}: ' if source else ''
        raise ParameterError(
            f'{where}{EXTENDS} = {shown(name)}: must name a shipped preset, one of '
            f'{", ".join(preset_names())}'
        )
    return resolve_preset(name)


def preset_values(name: Any, source: str = '') -> dict[str, Any]:
    """The dotted values a shipped preset names (over those of the preset it extends)."""
    return _file_values(_extended_preset(name, source), ())[0]


def _file_values(path: Path, seen: tuple[Path, ...]) -> tuple[dict[str, Any], bool]:
    """The dotted values of a params file over those of the preset it extends, if any; and
    whether it extends one."""
    flat = read_params_file(path)
    if EXTENDS not in flat:
        return flat, False
    name = flat.pop(EXTENDS)
    if path.resolve() in seen:
        raise ParameterError(f'{seen[0]}: {EXTENDS} = {name!r}: the presets extend in a circle')
    base, _ = _file_values(_extended_preset(name, str(path)), (*seen, path.resolve()))
    return {**base, **flat}, True


def load_vehicle(
    name_or_path: str | Path, overrides: Mapping[str, Any] | None = None
) -> VehicleParams:
    """Validated vehicle parameters from a preset name or params file, plus dotted overrides.

    A file outside the shipped presets must name every parameter or the preset it extends.
    """
    path = resolve_preset(name_or_path)
    flat, extends = _file_values(path, ())
    known = [spec.name for spec in param_specs()]
    missing = [name for name in known if name not in flat]
    # An unknown name is most likely a misspelt one: vehicle_params names it, more helpfully.
    if missing and not extends and not set(flat) - set(known) and not _is_preset(path):
        raise ParameterError(
            f'{path}: {len(missing)} vehicle parameters missing ({", ".join(missing[:4])}'
            f'{", ..." if len(missing) > 4 else ""}); a vehicle file names every parameter '
            f'or the preset it extends, e.g. "{EXTENDS}: ex4_car" under ros__parameters '
            f'(presets: {", ".join(preset_names())})'
        )
    if overrides:
        flat.update(overrides)
    return vehicle_params(flat, str(path))


def _is_preset(path: Path) -> bool:
    return path.resolve().parent == preset_folder().resolve()
