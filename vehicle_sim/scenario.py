"""Scenario files: duration, initial conditions, vehicle and timed command events (pure, no ROS).

A scenario is YAML::

    name: ex4_braking
    description: ...
    duration: 10.0            # [s] of sim time
    dt: 0.001                 # [s] fixed step
    vehicle: ex4_car          # preset name or params-file path (relative to the scenario file)
    parameters: {chassis.brake_bias_front: 0.75}   # overrides of the vehicle: dotted, or nested
                                                   # as in the presets ({chassis: {mass: ..}})
    initial: {u: 20.0, v: 0.0, r: 0.0}              # wheel speeds: zero longitudinal slip
    events:
      - {channel: steering_angle, type: step, time: 1.0, value: 0.02}
      - {channel: brake_torque, type: ramp, start: 5.0, end: 6.0, value: 1500.0}
      - {channel: steering_angle, type: sine, start: 1.0, end: 9.0, amplitude: 0.03,
         frequency: 0.5}
      - {channel: steering_angle, type: chirp, start: 1.0, end: 21.0, amplitude: 0.035,
         f0: 0.1, f1: 2.0}
      - {channel: steering_angle, type: sine_dwell, start: 1.0, amplitude: 0.1,
         frequency: 0.7, dwell: 0.5}   # FMVSS 126 shape; frequency, dwell default to these
      - {channel: drive_torque, type: piecewise, steps: [0, 1375], values: [0.0, 250.0]}

Each channel's command is the sum of its events. Event times are rounded to whole steps, so a
step at t = 1.000 s is in force exactly from step k = 1000 (dt = 1 ms) on. An event may end after
the duration (its shape is kept, the run stops at the duration). Every step's sum must lie within
the limits live commands get (:mod:`vehicle_sim.command_limits`); that is checked at load time.
A ``piecewise`` event holds ``values[i]`` from step ``steps[i]`` on (exact: replay writes it).
"""

from __future__ import annotations

import math
import unicodedata
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from itertools import chain
from pathlib import Path
from typing import Any

from .catalogue import description_of, duration_of, top_fields
from .catalogue import scenario_names as scenario_names
from .catalogue import shipped_scenario_dir as shipped_scenario_dir
from .command_limits import CommandLimits
from .control.spec import ControllerSpec, parse_controllers
from .control.timing import ControlTiming
from .errors import ParameterError, ScenarioError, shown
from .events import CHANNELS as CHANNELS
from .events import EVENT_TYPES as EVENT_TYPES
from .events import Channel as Channel
from .events import Event as Event
from .events import EventType as EventType
from .events import Fields, parse_event
from .events import sine_dwell as sine_dwell
from .input_files import regular_file
from .params import VehicleParams, flatten, load_vehicle, param_specs
from .physics.chassis import Commands
from .physics.step import BYTES_PER_STEP
from .yaml_file import read_yaml

# Most events a scenario may list: an event per 0.36 s over the longest run (3600 s), far more
# than any manoeuvre needs; such a file (0.8 MB) loads in about 3 s here, linear in the events
# (benchmarks/bench_scenario_load.py).
MAX_EVENTS = 10_000
# Most memory the rows of a run may need (BYTES_PER_STEP per step, steps + 1 rows): the
# in-process runner keeps them all. 4 GiB holds 3600 s at dt = 0.2 ms; the longest run at the
# default 1 ms needs 0.81 GB.
MAX_RUN_BYTES = 4 * 1024**3


@dataclass(frozen=True)
class Scenario:
    """A loaded, validated scenario; ``source`` names its file in error messages."""

    name: str
    description: str
    duration: float  # [s]
    dt: float  # [s]
    vehicle: str  # preset name or resolved file path
    parameters: Mapping[str, Any]
    initial_u: float  # [m/s]
    initial_v: float  # [m/s]
    initial_r: float  # [rad/s]
    events: tuple[Event, ...]
    source: str = ''
    controllers: tuple[ControllerSpec, ...] = ()  # closed loop (vehicle_sim.control.spec)
    control: ControlTiming = ControlTiming()  # control_period, control_delay [steps]

    @property
    def steps(self) -> int:
        """Number of integration steps; the run has steps + 1 rows (t = 0 .. duration)."""
        return round(self.duration / self.dt)

    def commands(self, k: int) -> Commands:
        """Commands in force at step k: per channel, the sum of its events (exact, rounded
        once: the same whatever the events' order)."""
        terms: dict[str, list[float]] = {channel: [] for channel in CHANNELS}
        for ev in self.events:
            if k >= ev.start_step:
                terms[ev.channel].append(ev.at(k, self.dt))
        return Commands(*(_ExactSum().plus(terms[channel]) for channel in CHANNELS))

    def _changing(self) -> list[tuple[int, int]]:
        """Disjoint sorted step ranges [first, last] (within 0..steps) where a command changes.

        Outside them every command equals its value at the previous step. Events are clipped to
        the run, so an event ending long after the duration costs nothing.
        """
        spans = sorted(
            (ev.start_step, min(ev.last_change, self.steps))
            for ev in self.events
            if ev.start_step <= self.steps
        )
        merged: list[tuple[int, int]] = []
        for first, last in spans:
            if merged and first <= merged[-1][1] + 1:
                merged[-1] = (merged[-1][0], max(merged[-1][1], last))
            else:
                merged.append((first, last))
        return merged

    def iter_commands(self) -> Iterator[tuple[int, Commands]]:
        """(k, commands(k)) for k = 0 and every step where a command may change, in order.

        One sweep: an event is evaluated only from its start to its last change, then its
        constant value joins its channel's exact sum of settled events, so the work is the
        events' changing steps within the run, not steps x events.
        """
        channel = {name: i for i, name in enumerate(CHANNELS)}
        pending = sorted(
            (
                (ev, channel[ev.channel], ev.last_change)
                for ev in self.events
                if ev.start_step <= self.steps
            ),
            key=lambda item: item[0].start_step,
            reverse=True,
        )
        settled = tuple(_ExactSum() for _ in CHANNELS)
        active: list[tuple[Event, int, int]] = []
        dt = self.dt
        steps = chain([0], (k for a, b in self._changing() for k in range(max(a, 1), b + 1)))
        for k in steps:
            while pending and pending[-1][0].start_step <= k:
                active.append(pending.pop())
            terms: tuple[list[float], ...] = ([], [], [])
            changing = []
            for item in active:
                ev, c, last = item
                if last <= k:  # constant from here on: at(k) = at(last_change)
                    settled[c].add(ev.at(k, dt))
                else:
                    changing.append(item)
                    terms[c].append(ev.at(k, dt))
            active = changing
            yield k, Commands(*(total.plus(t) for total, t in zip(settled, terms, strict=True)))

    def command_list(self) -> list[Commands]:
        """``commands(k)`` for every step k = 0..steps (computed only where an event changes)."""
        out: list[Commands] = []
        for k, cmd in self.iter_commands():
            if k > len(out):  # the steps since the last change repeat its commands
                out.extend([out[-1]] * (k - len(out)))
            out.append(cmd)
        out.extend([out[-1]] * (self.steps + 1 - len(out)))
        return out

    def check_commands(self, limits: CommandLimits) -> None:
        """Raise ScenarioError unless every step's commands lie within ``limits``."""
        for k, cmd in self.iter_commands():
            for channel, value in zip(CHANNELS, cmd, strict=True):
                problem = limits.problem(channel, value)
                if problem:
                    active = [
                        ev.label
                        for ev in self.events
                        if ev.channel == channel and ev.at(k, self.dt) != 0.0
                    ]
                    verb = 'gives' if len(active) == 1 else 'give'
                    raise ScenarioError(
                        f'{self.source}: {" + ".join(active)} {verb} {channel} = {value!r} '
                        f'at t = {k * self.dt:g} s: {problem}'
                    )

    def load_vehicle(self, vehicle: str | Path | None = None) -> VehicleParams:
        """The validated vehicle: the scenario's own (or ``vehicle``, a preset or params file)
        with the scenario's overrides; the scenario's commands are checked against its limits.
        """
        if vehicle is None:
            try:
                params = load_vehicle(self.vehicle, self.parameters)
            except ParameterError as err:
                raise ScenarioError(f'{self.source}: vehicle: {err}') from err
        else:
            params = load_vehicle(vehicle, self.parameters)
        self.check_commands(CommandLimits.of(params.chassis))
        return params


class _ExactSum:
    """A sum of floats kept exact: the finite terms as one integer in units of 2**-1074 (every
    finite float is a whole number of them), inf and nan apart. ``value`` rounds it once to the
    nearest float, so a sum does not depend on the order of its terms."""

    __slots__ = ('cached', 'other', 'units')

    def __init__(self, units: int = 0, other: float = 0.0) -> None:
        self.units, self.other = units, other
        self.cached: float | None = None

    def add(self, x: float) -> None:
        """Add the term ``x``."""
        self.cached = None
        if math.isfinite(x):
            numerator, denominator = x.as_integer_ratio()  # denominator: a power of two
            self.units += numerator << (_UNIT_BITS + 1 - denominator.bit_length())
        else:
            self.other += x

    def plus(self, terms: list[float]) -> float:
        """The float nearest this sum plus ``terms`` (the sum itself unchanged)."""
        if not terms:
            return self.value
        if self.units == 0 and self.other == 0.0 and len(terms) <= 2:
            # 0 + a + b rounded once is the float sum (IEEE 754 rounds each operation), and
            # adding 0.0 turns -0.0 into the exact sum's 0.0.
            return 0.0 + terms[0] + (terms[1] if len(terms) == 2 else 0.0)
        total = _ExactSum(self.units, self.other)
        for x in terms:
            total.add(x)
        return total.value

    @property
    def value(self) -> float:
        """The float nearest the sum (ties to even; +-inf past the float range)."""
        if self.cached is None:
            if self.other != 0.0 or math.isnan(self.other):
                self.cached = self.other
            else:
                try:
                    self.cached = self.units / _UNIT  # int / int: correctly rounded
                except OverflowError:
                    self.cached = math.copysign(math.inf, self.units)
        return self.cached


_UNIT_BITS = 1074
_UNIT = 1 << _UNIT_BITS


def resolve_scenario(name_or_path: str | Path) -> Path:
    """A shipped scenario name or a path -> the file path."""
    path = Path(name_or_path)
    if path.suffix in ('.yaml', '.yml') or path.exists():
        return regular_file(path, ScenarioError, 'scenario file')
    candidate = shipped_scenario_dir() / f'{name_or_path}.yaml'
    if not candidate.is_file():
        names = scenario_names()
        raise ScenarioError(
            f'scenario {str(name_or_path)!r} not found; give a path or one of: {", ".join(names)}'
        )
    return candidate


def parse_scenario(data: Any, source: str, base: Path | None = None) -> Scenario:
    """Validate a scenario mapping; ``source`` names the file in error messages.

    Args:
        data: The mapping as read from YAML.
        source: The file, named in messages.
        base: Directory a relative vehicle file is looked up in first (None: as given).

    Returns:
        The scenario.

    Raises:
        ScenarioError: A field is missing or invalid (naming it)."""
    top = top_fields(data, source)
    dt = top.number('dt', 0.001, low=1e-5, high=0.01)
    if abs(round(dt * 1e9) - dt * 1e9) > 1e-3:
        raise ScenarioError(f'{source}.dt = {dt!r}: must be a whole number of nanoseconds')
    duration = duration_of(top)
    _check_memory(duration, dt, source)
    vehicle = top.text('vehicle', 'ex4_car')
    if base is not None and vehicle.endswith(('.yaml', '.yml')):
        candidate = base / vehicle
        if candidate.is_file():
            vehicle = str(candidate)
    initial = data.get('initial') or {}
    if not isinstance(initial, Mapping):
        raise ScenarioError(f'{source}.initial = {shown(initial)}: must be a mapping of u, v, r')
    init = Fields(initial, f'{source}.initial', ('u', 'v', 'r'))
    name = _file_name_part(top.text('name', Path(source).stem), source)
    controllers, control = parse_controllers(data, source)
    return Scenario(
        name=name,
        description=description_of(top),
        duration=duration,
        dt=dt,
        vehicle=vehicle,
        parameters=_parameters(data.get('parameters') or {}, source),
        initial_u=init.number('u', 20.0, low=-100.0, high=150.0),
        initial_v=init.number('v', 0.0, low=-100.0, high=100.0),
        initial_r=init.number('r', 0.0, low=-10.0, high=10.0),
        events=_events(data.get('events') or [], source, dt),
        source=source,
        controllers=controllers,
        control=control,
    )


def _check_memory(duration: float, dt: float, source: str) -> None:
    """ScenarioError unless the rows of a run of ``duration`` at ``dt`` [s] fit MAX_RUN_BYTES."""
    rows = round(duration / dt) + 1
    if rows * BYTES_PER_STEP > MAX_RUN_BYTES:
        raise ScenarioError(
            f'{source}: duration {duration:g} s at dt = {dt:g} s is {rows} steps, which need '
            f'{rows * BYTES_PER_STEP / 1e9:.1f} GB ({BYTES_PER_STEP} bytes per step); at most '
            f'{MAX_RUN_BYTES / 1e9:.1f} GB ({MAX_RUN_BYTES // BYTES_PER_STEP} steps) are allowed'
        )


def _parameters(raw: Any, source: str) -> dict[str, Any]:
    """The vehicle overrides of ``parameters:`` as dotted names; nested mappings
    (``chassis: {mass: ..}``, as in the presets) are flattened."""
    if not isinstance(raw, Mapping):
        raise ScenarioError(f'{source}.parameters = {shown(raw)}: must be a mapping of names')
    try:
        flat = flatten(raw)
    except ParameterError as err:
        raise ScenarioError(f'{source}.parameters: {err}') from err
    known = {spec.name for spec in param_specs()}
    unknown = sorted(set(flat) - known)
    if unknown:
        raise ScenarioError(
            f'{source}.parameters: unknown vehicle parameter {shown(unknown[0])}; allowed: '
            f'{", ".join(sorted(known))}'
        )
    return flat


def _events(raw: Any, source: str, dt: float) -> tuple[Event, ...]:
    """The ``events:`` list parsed, at most MAX_EVENTS."""
    if not isinstance(raw, list):
        raise ScenarioError(f'{source}.events = {shown(raw)}: must be a list of events')
    if len(raw) > MAX_EVENTS:
        raise ScenarioError(
            f'{source}.events: {len(raw)} events; at most {MAX_EVENTS} are allowed'
        )
    return tuple(parse_event(e, f'{source}.events[{i}]', dt, i) for i, e in enumerate(raw))


MAX_NAME_CHARS = 200  # a name is part of file names: `bags/<name>-<stamp>`, the log folder


def _file_name_part(name: str, source: str) -> str:
    """``name`` if it can be part of a file name: 1 to MAX_NAME_CHARS characters, no path
    separator, no control character (newline, tab, escape), not starting with '.'."""
    bad = next((c for c in name if c in '/\\' or unicodedata.category(c) == 'Cc'), None)
    if bad is not None or not name or name.startswith('.') or len(name) > MAX_NAME_CHARS:
        raise ScenarioError(
            f'{source}.name = {shown(name)}: a scenario name is part of file names '
            f'(bags/<name>-<time>): 1 to {MAX_NAME_CHARS} characters, no / or \\, no control '
            "character, not starting with '.'"
        )
    return name


def load_scenario(name_or_path: str | Path, *, check_vehicle: bool = True) -> Scenario:
    """Load and validate a scenario by shipped name or path; its vehicle and its commands (against
    that vehicle's limits) are validated too, unless ``check_vehicle`` is False (a listing: they
    take most of the time)."""
    path = resolve_scenario(name_or_path)
    data = read_yaml(path, ScenarioError, 'scenario')
    scenario = parse_scenario(data, str(path), path.parent)
    if check_vehicle:
        scenario.load_vehicle()
    return scenario
