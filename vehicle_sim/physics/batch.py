"""The batch engine: many open-loop cases stepped together as NumPy arrays.

:func:`run_batch` answers every case as :func:`vehicle_sim.runner.run` does, within rounding:
the cases it can step together (open loop, one-tyre brush axles on both ends: the Exercise-4
car and its variants, any vehicle and tyre parameter, initial state or event) are grouped by
their step structure (:class:`~vehicle_sim.physics.batch_step.Structure`: dt and the chassis
branches) and stepped as arrays (:mod:`~vehicle_sim.physics.batch_step`), padded to the
longest case of a group and cut to each case's own rows. Every other case (closed loop, another
tyre model, two tyres on an axle) runs through the scalar runner inside :func:`run_batch`. A
case whose rows are not all finite is run again by the scalar runner, so its
:class:`~vehicle_sim.runner.DivergedRun` (message and rows) is the scalar one, returned, not
raised, and the other cases go on.

The arrays do the scalar step's float operations in its order; the transcendental functions
are the same ones (``math.cos``/``math.sin`` of the steer per command, ``math.hypot``'s
algorithm), except ``np.cos``/``np.sin`` of the yaw and ``np.arctan2`` of the slip angle, which
only the rows read (x, y, yaw and alpha may differ from the scalar run in the last bit).

Memory: a group's results are one array (cases, steps, columns), 224 bytes a case and step, and
each case's rows a view of it (no copy per case); the stepping works in one chunk of rows
(about 18 kB a case) allocated once per group and reused chunk after chunk, and tiles of each
chunk are transposed into the results.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..errors import SimulationError
from ..params import VehicleParams
from ..runner import DivergedRun, SimResult, run
from ..scenario import Scenario
from .batch_step import Carry, Commands, Rows, Structure, Vehicles, finish_chunk, step_chunk
from .batch_step import structure as step_structure
from .brush import BrushTyre
from .step import COLUMNS, VehicleModel, initial_state

#: Steps per chunk: the rows of a chunk (WIDTH floats a case a step) are finished at once.
CHUNK_STEPS = 64
#: Most cases stepped together by default (a chunk's rows take about 18 kB a case).
MAX_CASES = 1024
#: The tiles of the rows' transposition from step-major to case-major (steps, cases).
TILE_STEPS, TILE_CASES = 8, 64
Outcome = SimResult | SimulationError


def run_batch(
    scenarios: Sequence[Scenario],
    *,
    vehicles: Sequence[VehicleParams] | None = None,
    max_cases: int = MAX_CASES,
) -> list[SimResult | SimulationError]:
    """Run every scenario (each with its own vehicle unless ``vehicles`` gives one per case).

    Args:
        scenarios: The cases.
        vehicles: One vehicle per case instead of the scenarios' own (None: their own, loaded
            and checked as :meth:`Scenario.load_vehicle` does; its errors are raised).
        max_cases: Most cases stepped together (more amortise NumPy's cost per call; the
            results take 224 bytes a case and step whatever the number).

    Returns:
        Per case, in order: its :class:`SimResult` (the rows :func:`vehicle_sim.runner.run`
        gives) or the :class:`DivergedRun` the scalar runner raises for it.

    Raises:
        ValueError: ``vehicles`` does not give one vehicle per scenario, or ``max_cases`` < 1."""
    if vehicles is not None and len(vehicles) != len(scenarios):
        raise ValueError(f'{len(vehicles)} vehicles for {len(scenarios)} scenarios')
    if max_cases < 1:
        raise ValueError(f'max_cases {max_cases}: at least 1')
    params = [
        vehicles[i] if vehicles is not None else sc.load_vehicle()
        for i, sc in enumerate(scenarios)
    ]
    out: list[Outcome | None] = [None] * len(scenarios)
    groups: dict[Structure, list[int]] = {}
    models: list[VehicleModel] = []
    for i, (sc, p) in enumerate(zip(scenarios, params, strict=True)):
        model = p.build()
        models.append(model)
        if batchable(sc, model):
            groups.setdefault(step_structure(model, sc.dt), []).append(i)
        else:
            out[i] = scalar(sc, p)
    for kind, members in groups.items():
        for start in range(0, len(members), max_cases):
            block = members[start : start + max_cases]
            cases = [(scenarios[i], params[i], models[i]) for i in block]
            for i, outcome in zip(block, _run_group(kind, cases), strict=True):
                out[i] = outcome
    answered = [outcome for outcome in out if outcome is not None]
    assert len(answered) == len(out)  # every case is in a group or was run by the runner
    return answered


def batchable(scenario: Scenario, model: VehicleModel) -> bool:
    """Whether the arrays can step ``scenario`` on ``model``: open loop, and a one-tyre brush
    axle at both ends."""
    axles = (model.front, model.rear)
    return not scenario.controllers and all(
        type(axle.tyre) is BrushTyre and axle.tyres == 1 for axle in axles
    )


def scalar(scenario: Scenario, params: VehicleParams) -> Outcome:
    """The scalar runner's answer for one case: its result, or its divergence returned."""
    try:
        return run(scenario, params)
    except DivergedRun as err:
        return err


def _run_group(
    kind: Structure, cases: list[tuple[Scenario, VehicleParams, VehicleModel]]
) -> list[Outcome]:
    """The cases of one step structure stepped together, each cut to its own rows."""
    rows = [sc.steps + 1 for sc, _, _ in cases]
    total, n = max(rows), len(cases)
    veh = Vehicles.of([model for _, _, model in cases])
    index, values = _command_table([sc for sc, _, _ in cases], total)
    chunk = Rows(min(CHUNK_STEPS, total), n)
    start = _initial(cases, veh, chunk)
    carry = Carry(*(a.copy() for a in (start.ax, start.ay, start.x, start.y, start.yaw)))
    data = np.empty((n, total, len(COLUMNS)))
    diverged = np.zeros(n, dtype=bool)
    with np.errstate(all='ignore'):
        for first in range(0, total, CHUNK_STEPS):
            last = min(first + CHUNK_STEPS, total)
            cmd = _chunk_commands(veh, index[first:last], values)
            step_chunk(veh, kind, chunk, cmd, carry)
            finish_chunk(veh, kind, carry, cmd, first, chunk)
            _transpose_into(data, chunk.data[: last - first], first)
            chunk.carry(last - first, carry)
            diverged |= _reset_non_finite(chunk, carry, start)
    out: list[Outcome] = []
    for i, (sc, p, _) in enumerate(cases):
        own = data[i, : rows[i]]
        if diverged[i] or not np.isfinite(own).all():
            out.append(scalar(sc, p))  # the scalar runner's DivergedRun, message and rows
        else:
            out.append(SimResult(sc, p, own))
    return out


def _transpose_into(data: NDArray[np.float64], chunk: NDArray[np.float64], first: int) -> None:
    """``data[:, first:first + steps] = chunk[:, :columns].transpose(2, 0, 1)`` in tiles of a
    few steps and cases (a whole-chunk transposed copy misses the cache on every element: about
    20 times slower here)."""
    steps, _, n = chunk.shape
    columns = data.shape[2]
    for k in range(0, steps, TILE_STEPS):
        rows = slice(first + k, first + min(k + TILE_STEPS, steps))
        for i in range(0, n, TILE_CASES):
            tile = chunk[k : k + TILE_STEPS, :columns, i : i + TILE_CASES]
            data[i : i + TILE_CASES, rows] = tile.transpose(2, 0, 1)


class _Start(NamedTuple):
    """Every case's state at step 0 (body velocities and wheel speeds are in the rows)."""

    body: NDArray[np.float64]  # (3, cases): u, v, r
    omega: NDArray[np.float64]  # (2, cases): front, rear
    ax: NDArray[np.float64]
    ay: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    yaw: NDArray[np.float64]


def _initial(
    cases: list[tuple[Scenario, VehicleParams, VehicleModel]], veh: Vehicles, chunk: Rows
) -> _Start:
    """Every case's state at step 0 (:func:`~vehicle_sim.physics.step.initial_state`), put
    into the chunk's first row; the constant axle loads into every row."""
    states = [
        initial_state(
            model, sc.initial_u, sc.initial_v, sc.initial_r, sc.commands(0).steering_angle
        )
        for sc, _, model in cases
    ]
    body = np.array([s.chassis for s in states], dtype=np.float64).T
    omega = np.array(
        [[s.omega_front for s in states], [s.omega_rear for s in states]], dtype=np.float64
    )
    u, v, r, x, y, yaw, ax, ay = body
    start = _Start(np.stack((u, v, r)), omega, ax, ay, x, y, yaw)
    chunk.body[0], chunk.omega[0] = start.body, start.omega
    chunk.fz[:, 0] = veh.static_front  # without load transfer (the step overwrites them)
    chunk.fz[:, 1] = veh.weight_cos - veh.static_front
    return start


def _reset_non_finite(chunk: Rows, carry: Carry, start: _Start) -> NDArray[np.bool_]:
    """The cases whose state is no longer finite, set back to their start (they are run again
    by the scalar runner; this keeps their NaNs off the rare branches of the others' steps)."""
    body, omega = chunk.body[0], chunk.omega[0]
    total = body.sum(axis=0) + omega.sum(axis=0) + carry.ax + carry.ay
    bad: NDArray[np.bool_] = ~np.isfinite(total + carry.x + carry.y + carry.yaw)
    if bad.any():
        body[:, bad], omega[:, bad] = start.body[:, bad], start.omega[:, bad]
        for name in ('ax', 'ay', 'x', 'y', 'yaw'):
            getattr(carry, name)[bad] = getattr(start, name)[bad]
    return bad


def _command_table(
    scenarios: list[Scenario], total: int
) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Each case's commands by step: (total, cases) indices into the rows (delta, drive,
    brake, cos delta, sin delta) of the commands where they change, forward filled (the steps
    past a case's own end repeat its last commands: :meth:`Scenario.command_list`'s values)."""
    index = np.zeros((total, len(scenarios)), dtype=np.intp)
    values: list[tuple[float, float, float, float, float]] = []
    for i, sc in enumerate(scenarios):
        for k, (delta, drive, brake) in sc.iter_commands():
            index[k, i] = len(values)
            values.append((delta, drive, brake, math.cos(delta), math.sin(delta)))
    np.maximum.accumulate(index, axis=0, out=index)
    return index, np.array(values, dtype=np.float64)


def _chunk_commands(
    veh: Vehicles, index: NDArray[np.intp], values: NDArray[np.float64]
) -> Commands:
    """The commands of a chunk's steps (``index``: its rows of the command table)."""
    delta, drive, brake, cos, sin = (values[:, c][index] for c in range(5))
    axle_drive = drive[:, None, :] * veh.drive_split
    axle_brake = brake[:, None, :] * veh.brake_split
    return Commands(delta, cos, sin, drive, brake, axle_drive, axle_brake)
