"""The tyre models by name: one registration line per model, its physics in its own module.

A model is a frozen parameter dataclass and a tyre class that follows
:class:`~vehicle_sim.physics.tyre_types.TyreModel`. Registering it (one ``register`` line,
below or in a test) makes it selectable as ``<axle>_tyre.model: <name>`` with its parameters
in the block ``<axle>_tyre.<name>.*``, in presets, params files, the nodes and the runner,
and puts it under the tyre property tests (``test/physics/test_properties.py``).
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

from .brush import BrushParams, BrushTyre
from .linear_tyre import LinearTyre, LinearTyreParams
from .magic_formula import MagicFormulaParams, MagicFormulaTyre
from .tyre_types import TyreModel

P = TypeVar('P')
_NAME = re.compile(r'[a-z][a-z0-9_]*')  # one segment of a dotted ROS parameter name


def _no_friction_limit(params: Any) -> float | None:
    return None


@dataclass(frozen=True)
class TyreModelSpec(Generic[P]):
    """One tyre model.

    name: the value of ``<axle>_tyre.model`` and the name of the model's parameter block;
    params: the block's frozen dataclass; every field has a default (the block's defaults) and
    one is ``radius`` [m], the effective rolling radius;
    build: the tyre object from its parameters, called once when a vehicle is built (the step
    then calls the object's ``evaluate`` directly: the registry costs nothing per step);
    friction: peak |F| / Fz [-] of the parameters, the limit the property tests check and the
    report's saturation test uses; None for a model without one. (The Magic Formula's D is
    its peak with load sensitivity off; with it, the peak is D times the load factor.)
    """

    name: str
    params: type[P]
    build: Callable[[P], TyreModel]
    friction: Callable[[P], float | None] = _no_friction_limit


TYRE_MODELS: dict[str, TyreModelSpec[Any]] = {}
"""The registered models by name, in registration order (the order of the parameter blocks)."""


def register(
    name: str,
    params: type[P],
    build: Callable[[P], TyreModel],
    friction: Callable[[P], float | None] = _no_friction_limit,
) -> TyreModelSpec[P]:
    """Add a model to :data:`TYRE_MODELS` (fields as :class:`TyreModelSpec`); a name that is
    taken or not a lower-case identifier is a programming error (ValueError).

    Args:
        name: The model's name in parameter files.
        params: Its frozen params dataclass.
        build: Builds the model from its params.
        friction: Peak |F| / Fz [-] of the params (None: no limit).

    Returns:
        The registry entry.

    Raises:
        ValueError: The name is taken or not a lower-case identifier."""
    if not _NAME.fullmatch(name):
        raise ValueError(f'tyre model name {name!r}: must match {_NAME.pattern}')
    if name in TYRE_MODELS:
        raise ValueError(f'tyre model {name!r} is already registered')
    if not dataclasses.is_dataclass(params):
        raise ValueError(f'tyre model {name!r}: params must be a dataclass')
    spec: TyreModelSpec[P] = TyreModelSpec(name, params, build, friction)
    TYRE_MODELS[name] = spec
    return spec


register('brush', BrushParams, BrushTyre, friction=lambda p: p.mu)
register('magic_formula', MagicFormulaParams, MagicFormulaTyre, friction=lambda p: p.surface.d)
register('linear', LinearTyreParams, LinearTyre, friction=lambda p: p.mu or None)  # 0: no limit
