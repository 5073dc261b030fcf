"""Sweep files: a scenario, its swept keys and their values; checked before anything runs.

A sweep file is YAML::

    scenario: ex4_step_steer_small     # shipped name or path (relative to this file)
    vehicle: ex4_car                   # optional: preset or params file instead of its own
    grid:                              # every combination of these lists
      chassis.mass: [1100.0, 1300.0]
      front_tyre.brush.mu: [0.8, 1.0]
    samples:                           # optional: n draws (seeded) of each case of the grid
      n: 4
      seed: 1
      initial.u: {uniform: [15.0, 25.0]}       # [lo, hi)
      events.0.value: {normal: [0.02, 0.002]}  # [mean, sd]

A key is a vehicle parameter (the dotted names of a scenario's ``parameters:``),
``initial.u`` / ``initial.v`` / ``initial.r``, ``duration``, or ``events.<index>.<field>``
(a field the scenario's event at that index has). The cases are the grid's product in the
file's key order (the last key fastest), each with the ``n`` samples (sample-minor); case
``i`` is the i-th of that order. A value is checked when its case is built (a bad one makes a
failed case); what this module refuses (a :class:`~vehicle_sim.errors.ParameterError` naming
the key and value) refuses the whole sweep before it starts.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ParameterError, ScenarioError, shown
from ..input_files import regular_file
from ..params import param_specs
from ..scenario import load_scenario, resolve_scenario
from ..yaml_file import read_yaml

TOP_KEYS = ('scenario', 'vehicle', 'grid', 'samples', 'description')
SCENARIO_KEYS = ('duration', 'initial.u', 'initial.v', 'initial.r')
DISTRIBUTIONS = ('uniform', 'normal')
MAX_CASES = 100_000  # a sweep's rows are held in memory (about 2 kB each) and in one table
Value = float | int | str | bool


@dataclass(frozen=True)
class Base:
    """What every case starts from: the scenario file's mapping, its path (named in errors,
    relative vehicle files looked up beside it) and the vehicle the sweep gives ('' : its own)."""

    data: Mapping[str, Any]
    source: str
    vehicle: str = ''


@dataclass(frozen=True)
class Case:
    """One case: its index in the sweep's order, its key (a digest of what defines it: a rerun
    keeps a done row only if the key is the same) and the swept keys' values."""

    case_id: int
    key: str
    overrides: tuple[tuple[str, Value], ...]


@dataclass(frozen=True)
class SweepSpec:
    """A checked sweep file: the base, the grid and the samples (each key: its values)."""

    base: Base
    grid: tuple[tuple[str, tuple[Value, ...]], ...]
    samples: tuple[tuple[str, tuple[float, ...]], ...]
    source: str

    @property
    def keys(self) -> tuple[str, ...]:
        """The swept keys: the grid's, then the samples', in the file's order."""
        return tuple(k for k, _ in self.grid) + tuple(k for k, _ in self.samples)

    def cases(self) -> list[Case]:
        """Every case, in the sweep's order (grid product, last key fastest; samples inside)."""
        grid_keys = [k for k, _ in self.grid]
        n = len(self.samples[0][1]) if self.samples else 1
        sample_keys = [k for k, _ in self.samples]
        digest = _base_digest(self.base)
        out: list[Case] = []
        for point in itertools.product(*(values for _, values in self.grid)):
            for i in range(n):
                drawn = [values[i] for _, values in self.samples]
                overrides = tuple(zip(grid_keys + sample_keys, [*point, *drawn], strict=True))
                out.append(Case(len(out), _case_key(digest, overrides), overrides))
        return out


def shipped_spec_dir() -> Path:
    """The shipped sweep files (``vehicle_sim/data/sweeps``)."""
    return Path(str(resources.files('vehicle_sim') / 'data' / 'sweeps'))


def resolve_spec(name_or_path: str | Path) -> Path:
    """A sweep file's path: a shipped sweep's name or a path."""
    path = Path(name_or_path)
    if path.suffix in ('.yaml', '.yml') or path.exists():
        return regular_file(path, ParameterError, 'sweep file')
    candidate = shipped_spec_dir() / f'{name_or_path}.yaml'
    if not candidate.is_file():
        names = sorted(p.stem for p in shipped_spec_dir().glob('*.yaml'))
        raise ParameterError(
            f'sweep {str(name_or_path)!r} not found; give a path or one of: {", ".join(names)}'
        )
    return candidate


def load_spec(name_or_path: str | Path) -> SweepSpec:
    """Read and check a sweep file (its scenario loaded and checked too).

    Raises:
        ParameterError: A key, list or distribution is invalid (naming it and its value).
        ScenarioError: The scenario does not load."""
    path = resolve_spec(name_or_path)
    data = read_yaml(path, ParameterError, 'sweep file')
    return parse_spec(data, str(path), path.parent)


def parse_spec(data: Any, source: str, folder: Path) -> SweepSpec:
    """Check a sweep mapping read from ``source``; relative paths are looked up in ``folder``.

    Args:
        data: The mapping as read from YAML.
        source: The file, named in messages.
        folder: Where relative scenario and vehicle files are looked up first.

    Returns:
        The sweep.

    Raises:
        ParameterError: A key, list or distribution is invalid.
        ScenarioError: The scenario does not load."""
    if not isinstance(data, Mapping):
        raise ParameterError(f'{source}: a sweep file must be a YAML mapping')
    unknown = sorted(set(map(str, data)) - set(TOP_KEYS))
    if unknown:
        raise ParameterError(
            f'{source}: unknown key {shown(unknown[0])}; allowed: {", ".join(TOP_KEYS)}'
        )
    base = _base(data, source, folder)
    allowed = _allowed_keys(base)
    grid = _grid(data.get('grid'), source, allowed)
    samples = _samples(data.get('samples'), source, allowed)
    twice = sorted({k for k, _ in grid} & {k for k, _ in samples})
    if twice:
        raise ParameterError(f'{source}: {twice[0]!r} is both in grid and in samples')
    if not grid and not samples:
        raise ParameterError(f'{source}: give grid:, samples: or both (nothing is swept)')
    count = math.prod(len(v) for _, v in grid) * (len(samples[0][1]) if samples else 1)
    if count > MAX_CASES:
        raise ParameterError(f'{source}: {count} cases; at most {MAX_CASES} are allowed')
    return SweepSpec(base, grid, samples, source)


def _text(data: Mapping[str, Any], key: str, source: str) -> str:
    value = data.get(key, '')
    if not isinstance(value, str) or (key == 'scenario' and not value):
        raise ParameterError(f'{source}: {key} = {shown(value)}: must be a name or a path')
    return value


def _base(data: Mapping[str, Any], source: str, folder: Path) -> Base:
    """The scenario (beside the sweep file first) and vehicle, loaded and checked now."""
    ref = _text(data, 'scenario', source)
    if ref.endswith(('.yaml', '.yml')) and (folder / ref).is_file():
        ref = str(folder / ref)
    vehicle = _text(data, 'vehicle', source)
    if vehicle.endswith(('.yaml', '.yml')) and (folder / vehicle).is_file():
        vehicle = str((folder / vehicle).resolve())
    path = resolve_scenario(ref)
    scenario = load_scenario(path, check_vehicle=False)
    scenario.load_vehicle(vehicle or None)
    return Base(read_yaml(path, ScenarioError, 'scenario'), str(path), vehicle)


def _allowed_keys(base: Base) -> dict[str, str]:
    """Every key a case may set: its name and the kind (shown in a refusal)."""
    allowed = {spec.name: 'vehicle parameter' for spec in param_specs()}
    allowed.update(dict.fromkeys(SCENARIO_KEYS, 'scenario field'))
    for i, event in enumerate(base.data.get('events') or []):
        for field in event:
            if field not in ('type', 'channel'):
                allowed[f'events.{i}.{field}'] = 'event field'
    return allowed


def _check_key(key: Any, where: str, allowed: Mapping[str, str]) -> str:
    if isinstance(key, str) and key in allowed:
        return key
    close = difflib.get_close_matches(str(key), list(allowed), n=1)
    hint = f'; did you mean {close[0]!r}?' if close else ''
    raise ParameterError(
        f"{where}: unknown key {shown(key)}: a vehicle parameter (as in a scenario's "
        f'parameters:), {", ".join(SCENARIO_KEYS)} or events.<index>.<field> of a field the '
        f"scenario's event has{hint}"
    )


def _kind(value: Any) -> str | None:
    """The kind of a swept value: number, text or flag (None: not a value)."""
    if isinstance(value, bool):
        return 'flag'
    if isinstance(value, int) or (isinstance(value, float) and math.isfinite(value)):
        return 'number'
    return 'text' if isinstance(value, str) else None


def _grid(raw: Any, source: str, allowed: Mapping[str, str]) -> tuple[Any, ...]:
    """The grid's (key, values): each a non-empty list of values of one kind."""
    if raw is None:
        return ()
    if not isinstance(raw, Mapping) or not raw:
        raise ParameterError(f'{source}: grid = {shown(raw)}: must be a mapping of keys to lists')
    out = []
    for key, values in raw.items():
        where = f'{source}: grid.{key}'
        _check_key(key, f'{source}: grid', allowed)
        if not isinstance(values, list) or not values:
            raise ParameterError(f'{where} = {shown(values)}: must be a non-empty list')
        kinds = {_kind(v) for v in values}
        if None in kinds or len(kinds) > 1:
            bad = next((v for v in values if _kind(v) is None), values)
            raise ParameterError(
                f'{where} = {shown(bad)}: the values must be finite numbers, texts or '
                'true/false, all of one kind'
            )
        out.append((key, tuple(values)))
    return tuple(out)


def _number(raw: Mapping[str, Any], key: str, source: str, *, low: int) -> int:
    value = raw.get(key)
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ParameterError(
            f'{source}: samples.{key} = {shown(value)}: must be an integer >= {low}'
        )
    return value


def _samples(raw: Any, source: str, allowed: Mapping[str, str]) -> tuple[Any, ...]:
    """The samples' (key, n drawn values), drawn now from the seed in the file's key order."""
    if raw is None:
        return ()
    if not isinstance(raw, Mapping):
        raise ParameterError(f'{source}: samples = {shown(raw)}: must be a mapping')
    n = _number(raw, 'n', source, low=1)
    seed = _number(raw, 'seed', source, low=0) if 'seed' in raw else 0
    drawn = []
    rng = np.random.default_rng(seed)
    for key, dist in raw.items():
        if key in ('n', 'seed'):
            continue
        _check_key(key, f'{source}: samples', allowed)
        name, lo, hi = _distribution(dist, f'{source}: samples.{key}')
        values = rng.uniform(lo, hi, n) if name == 'uniform' else rng.normal(lo, hi, n)
        drawn.append((key, tuple(float(v) for v in values)))
    if not drawn:
        raise ParameterError(f'{source}: samples: no key is sampled (give key: {{uniform: ..}})')
    return tuple(drawn)


def _distribution(dist: Any, where: str) -> tuple[str, float, float]:
    """(name, a, b) of ``{uniform: [lo, hi]}`` (lo < hi) or ``{normal: [mean, sd]}`` (sd > 0)."""
    ok = isinstance(dist, Mapping) and len(dist) == 1 and next(iter(dist)) in DISTRIBUTIONS
    args = next(iter(dist.values())) if ok else None
    if (
        ok
        and isinstance(args, list)
        and len(args) == 2
        and all(_kind(a) == 'number' for a in args)
    ):
        name, (a, b) = next(iter(dist)), (float(x) for x in args)
        if (name == 'uniform' and a < b) or (name == 'normal' and b > 0.0):
            return name, a, b
    raise ParameterError(
        f'{where} = {shown(dist)}: must be {{uniform: [lo, hi]}} with lo < hi or '
        '{normal: [mean, sd]} with sd > 0, finite numbers'
    )


def _base_digest(base: Base) -> str:
    """A digest of the scenario file's mapping and the sweep's vehicle."""
    text = json.dumps([base.data, base.vehicle], sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def _case_key(digest: str, overrides: Sequence[tuple[str, Value]]) -> str:
    """A case's key: 16 hex digits of the sha256 of the base and its values (repr: exact)."""
    text = json.dumps([digest, [(k, repr(v)) for k, v in overrides]])
    return hashlib.sha256(text.encode()).hexdigest()[:16]
