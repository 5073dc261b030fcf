"""In-process runner: a scenario through the pure step function, no ROS at all."""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from math import isfinite
from pathlib import Path

import numpy as np

from vehicle_sim.scenario import Scenario, load_scenario

from .command_limits import CommandLimits
from .control.interface import Controller
from .control.loop import ClosedLoop
from .errors import SimulationError
from .params import VehicleParams
from .physics import constant_speed, fused
from .physics.chassis import Commands
from .physics.step import BYTES_PER_STEP as BYTES_PER_STEP
from .physics.step import (
    COLUMNS,
    SimState,
    VehicleModel,
    divergence_message,
    initial_state,
    non_finite,
    step,
)
from .run_info import RunInfo

# Rows stepped at a time: the fused loop's unit of the finiteness check (a chunk with a
# non-finite row is stepped again by the reference loop from its first state); the reference
# loop's rows, Python tuples (about 1 kB each), go into the preallocated array a chunk at a time,
# which bounds the Python objects alive whatever the run's length.
CHUNK_ROWS = 1000
Rows = list[tuple[float, ...]]  # rows of COLUMNS
Bad = list[tuple[str, float]]  # the non-finite (quantity, value) pairs of a row


@dataclass(frozen=True)
class SimResult:
    """Time series of a run: one row per step, columns as in :data:`COLUMNS` (SI units)."""

    scenario: Scenario
    vehicle: VehicleParams
    data: np.ndarray  # shape (steps + 1, len(COLUMNS)); fewer rows for a diverged run

    @property
    def warnings(self) -> list[str]:
        """What the run warns of: a constant-speed run whose body slip left the range where
        holding u is fair (:mod:`vehicle_sim.physics.constant_speed`), once, with its time."""
        if not self.vehicle.chassis.holds_speed or not len(self.data):
            return []
        u, v = self.column('u'), self.column('v')
        i = constant_speed.first_outside(u, v)
        t = self.column('t')
        return [] if i is None else [constant_speed.warning(float(t[i]), float(u[i]), float(v[i]))]

    def column(self, name: str) -> np.ndarray:
        """The column ``name`` of :data:`COLUMNS`, one value per step."""
        return self.data[:, COLUMNS.index(name)]

    @property
    def columns(self) -> dict[str, np.ndarray]:
        return {name: self.data[:, i] for i, name in enumerate(COLUMNS)}

    def to_csv(self, path: str | Path) -> None:
        """The rows as CSV and, beside it, the run's scenario and vehicle (run_info sidecar)."""
        write_csv(path, self.data)
        RunInfo.of(self.scenario, self.vehicle).write_sidecar(path)


class DivergedRun(SimulationError):
    """A run stopped at its first non-finite row; ``result`` holds every row before it."""

    def __init__(self, message: str, result: SimResult) -> None:
        super().__init__(message)
        self.result = result


def write_csv(path: str | Path, data: np.ndarray) -> None:
    """Rows as CSV with the :data:`COLUMNS` header; floats written round-trip exact (repr)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        for start in range(0, len(data), CHUNK_ROWS):  # never all rows as Python floats at once
            writer.writerows(data[start : start + CHUNK_ROWS].tolist())


def run(
    scenario: Scenario,
    vehicle: VehicleParams | None = None,
    progress: Callable[[int, int], None] | None = None,
    controllers: Sequence[Controller] | None = None,
) -> SimResult:
    """Run ``scenario`` (with its own vehicle unless one is given) and return every step.

    With controllers (the scenario's ``controllers:``, or ``controllers`` given here instead)
    the run is a closed loop sampled with the scenario's control period and delay
    (:mod:`vehicle_sim.control.timing`).

    Memory: :data:`BYTES_PER_STEP` per step (8 a column). A row with a NaN or infinite value
    raises :class:`DivergedRun` naming the step, sim time and quantity, with the rows before.

    Args:
        scenario: The scenario.
        vehicle: Its vehicle instead (None: the scenario's own).
        progress: Called with (step, steps) as the run goes.
        controllers: Controllers instead of the scenario's.

    Returns:
        Every step's row.

    Raises:
        DivergedRun: A step's row is not finite."""
    params = vehicle if vehicle is not None else scenario.load_vehicle()
    model: VehicleModel = params.build()
    dt, steps = scenario.dt, scenario.steps
    state = initial_state(
        model,
        scenario.initial_u,
        scenario.initial_v,
        scenario.initial_r,
        scenario.commands(0).steering_angle,
    )
    commands = scenario.command_list()
    loop = _closed_loop(scenario, params, controllers)
    data = np.empty((len(commands), len(COLUMNS)))
    plan = fused.plan(model, dt) if loop is None else None
    for start in range(0, len(commands), CHUNK_ROWS):
        if progress is not None:
            progress(start, steps)
        rows: Rows = []
        stop = min(start + CHUNK_ROWS, len(commands))
        if plan is not None and (nxt := _fused_block(plan, state, commands, start, stop, data)):
            state = nxt
            continue
        if loop is None:
            state, bad = _open_loop_rows(model, state, commands, start, stop, dt, rows)
        else:
            state, bad = _closed_loop_rows(model, state, commands, loop, start, stop, dt, rows)
        if rows:
            data[start : start + len(rows)] = rows
        if bad:
            k = start + len(rows)
            partial = SimResult(scenario, params, data[:k])
            raise DivergedRun(divergence_message(k, k * dt, bad), partial)
    return SimResult(scenario, params, data)


def _fused_block(
    plan: fused.Plan,
    state: SimState,
    commands: list[Commands],
    start: int,
    stop: int,
    data: np.ndarray,
) -> SimState | None:
    """Steps start..stop-1 by the fused loop into ``data``'s rows; the state of step ``stop``, or
    None when a row is not finite or a step raised (the reference loop then steps them again
    over the same rows, to stop at the first non-finite row as it always did)."""
    block = data[start:stop]  # a view: the loop packs each row into it
    try:
        nxt = fused.run_chunk(plan, state, commands, range(start, stop), block)
    except (ArithmeticError, ValueError):
        return None
    return nxt if np.isfinite(block).all() else None


def _open_loop_rows(
    model: VehicleModel,
    state: SimState,
    commands: list[Commands],
    start: int,
    stop: int,
    dt: float,
    rows: Rows,
) -> tuple[SimState, Bad]:
    """Steps start..stop-1 on the scenario's commands into ``rows``; stops at a non-finite
    row, returning its non-finite quantities (else [])."""
    append = rows.append
    for k in range(start, stop):
        state, out = step(model, state, commands[k], k * dt, dt)
        # NaN or inf anywhere in the row makes the sum non-finite (a finite sum can only
        # overflow, which the exact check below tells apart).
        if not isfinite(sum(out)) and (bad := non_finite(zip(COLUMNS, out, strict=True))):
            return state, bad
        append(out)
    return state, []


def _closed_loop_rows(
    model: VehicleModel,
    state: SimState,
    commands: list[Commands],
    loop: ClosedLoop,
    start: int,
    stop: int,
    dt: float,
    rows: Rows,
) -> tuple[SimState, Bad]:
    """As :func:`_open_loop_rows`, the controllers' answers over the events' commands."""
    append = rows.append
    for k in range(start, stop):
        cmd = loop.commands(k, state.chassis, commands[k])
        state, out = step(model, state, cmd, k * dt, dt)
        if not isfinite(sum(out)) and (bad := non_finite(zip(COLUMNS, out, strict=True))):
            return state, bad
        append(out)
    return state, []


def _closed_loop(
    scenario: Scenario, params: VehicleParams, controllers: Sequence[Controller] | None
) -> ClosedLoop | None:
    """The closed loop of ``controllers`` (None: the scenario's own), or None for an open-loop
    run (no controllers)."""
    if controllers is None and scenario.controllers:
        controllers = _build_controllers(scenario, params)
    if not controllers:
        return None
    limits = CommandLimits.of(params.chassis)
    return ClosedLoop(controllers, scenario.control, scenario.dt, limits)


def _build_controllers(scenario: Scenario, params: VehicleParams) -> list[Controller]:
    """The scenario's controllers built for ``params``, sampled every control period."""
    sample_time = scenario.control.period * scenario.dt
    return [spec.build(params, sample_time) for spec in scenario.controllers]


def simulate(name_or_path: str | Path) -> SimResult:
    """Load a scenario by name or path and run it in-process."""
    return run(load_scenario(name_or_path))
