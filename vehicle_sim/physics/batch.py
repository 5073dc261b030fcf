"""The batch engine: many open-loop cases stepped by one compiled kernel, block after block.

:func:`iter_batch` answers every case as :func:`vehicle_sim.runner.run` does, bit for bit: the
cases it can step (open loop, one-tyre brush axles on both ends: the Exercise-4 car and its
variants, any vehicle and tyre parameter, chassis model and mode, initial state or event) go
through :mod:`~vehicle_sim.physics.batch_kernel` (numba, imported with this module) in blocks of
``block_cases``; every other case (closed loop, another tyre model, two tyres on an axle) runs
through the scalar runner in its place. A case whose rows are not all finite is run again by
the scalar runner, so its :class:`~vehicle_sim.runner.DivergedRun` (message and rows) is the
scalar one, returned, not raised, and the other cases go on.

Memory: a block's rows are one array (cases, rows, columns), 224 bytes a case and step, and
each case's rows a view of it. :func:`iter_batch` reuses that array block after block (by
default), so a caller that reduces each case's rows as they come (the sweep's ``batch``
engine) keeps one block's rows in memory whatever the number of cases; :func:`run_batch`
gives every block its own array and returns every case's rows.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from ..errors import SimulationError
from ..params import VehicleParams
from ..runner import DivergedRun, SimResult, run
from ..scenario import Scenario
from . import batch_kernel, fused
from .brush import BrushTyre
from .step import COLUMNS, VehicleModel, initial_state
from .wheel import Axle

#: Cases a block steps by default: its rows take 224 bytes a case and step (8 cases of 10 s:
#: 18 MB, which stay in this machine's 32 MB L3 cache for the caller to read; 64 cases, 143 MB,
#: measured 1.4 times slower), reused block after block by :func:`iter_batch`.
BLOCK_CASES = 8
Outcome = SimResult | SimulationError


class _Case(NamedTuple):
    """One batchable case, packed for the kernel (rows: steps + 1)."""

    position: int  # in the scenarios
    params: list[float]
    flags: tuple[int, int, int, int]
    start: tuple[float, ...]
    changes: list[int]
    values: list[tuple[float, float, float]]
    rows: int


def iter_batch(
    scenarios: Sequence[Scenario],
    *,
    vehicles: Sequence[VehicleParams] | None = None,
    block_cases: int = BLOCK_CASES,
    reuse: bool = True,
) -> Iterator[tuple[int, Outcome]]:
    """(index, outcome) of every case, in order, block by block.

    Args:
        scenarios: The cases.
        vehicles: One vehicle per case instead of the scenarios' own (None: their own, loaded
            and checked as :meth:`Scenario.load_vehicle` does; its errors are raised).
        block_cases: Cases stepped per kernel call (their rows are one array).
        reuse: The next block overwrites this block's rows (a :class:`SimResult`'s data is a
            view: copy what you keep before taking the next case of another block); False:
            every block gets its own array.

    Yields:
        Per case: its :class:`SimResult` (the rows :func:`vehicle_sim.runner.run` gives) or
        the :class:`DivergedRun` the scalar runner raises for it.

    Raises:
        ValueError: ``vehicles`` does not give one vehicle per scenario, or ``block_cases`` <
            1."""
    if vehicles is not None and len(vehicles) != len(scenarios):
        raise ValueError(f'{len(vehicles)} vehicles for {len(scenarios)} scenarios')
    if block_cases < 1:
        raise ValueError(f'block_cases {block_cases}: at least 1')
    buffer = np.empty((0, 0, len(COLUMNS)))
    finite = np.zeros(0, dtype=np.bool_)
    for first in range(0, len(scenarios), block_cases):
        block = range(first, min(first + block_cases, len(scenarios)))
        params = [
            vehicles[i] if vehicles is not None else scenarios[i].load_vehicle() for i in block
        ]
        models = [p.build() for p in params]
        packed = [
            _pack(i, scenarios[i], model)
            for i, model in zip(block, models, strict=True)
            if batchable(scenarios[i], model)
        ]
        if packed:
            most = max(case.rows for case in packed)
            if not reuse or buffer.shape[0] < len(packed) or buffer.shape[1] < most:
                buffer = np.empty((len(packed) if not reuse else block_cases, most, len(COLUMNS)))
            finite = _step(packed, buffer)
        stepped = {case.position: j for j, case in enumerate(packed)}
        for i, p in zip(block, params, strict=True):
            j = stepped.get(i)
            if j is None or not finite[j]:
                yield i, scalar(scenarios[i], p)
            else:
                yield i, SimResult(scenarios[i], p, buffer[j, : packed[j].rows])


def run_batch(
    scenarios: Sequence[Scenario],
    *,
    vehicles: Sequence[VehicleParams] | None = None,
    max_cases: int = BLOCK_CASES,
) -> list[SimResult | SimulationError]:
    """Every case's outcome, in order: :func:`iter_batch` with every block's rows kept.

    Args:
        scenarios: The cases.
        vehicles: One vehicle per case instead of the scenarios' own.
        max_cases: Cases stepped per kernel call.

    Returns:
        Per case, in order: its :class:`SimResult` or the :class:`DivergedRun` of the scalar
        runner.

    Raises:
        ValueError: ``vehicles`` does not give one vehicle per scenario, or ``max_cases`` < 1."""
    if max_cases < 1:
        raise ValueError(f'max_cases {max_cases}: at least 1')
    outcomes = iter_batch(scenarios, vehicles=vehicles, block_cases=max_cases, reuse=False)
    return [outcome for _, outcome in outcomes]


def batchable(scenario: Scenario, model: VehicleModel) -> bool:
    """Whether the kernel can step ``scenario`` on ``model``: open loop, and a one-tyre brush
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


def _step(cases: list[_Case], out: NDArray[np.float64]) -> NDArray[np.bool_]:
    """The kernel over ``cases`` into ``out``'s first ones; whether each case's rows are finite."""
    offsets = np.cumsum([0] + [len(case.changes) for case in cases])
    finite = np.zeros(len(cases), dtype=np.bool_)
    batch_kernel.run_block(
        np.array([case.params for case in cases], dtype=np.float64),
        np.array([case.flags for case in cases], dtype=np.int64),
        np.array([case.start for case in cases], dtype=np.float64),
        np.array([case.rows for case in cases], dtype=np.int64),
        offsets.astype(np.int64),
        np.array([k for case in cases for k in case.changes], dtype=np.int64),
        np.array([c for case in cases for c in case.values], dtype=np.float64).reshape(-1, 3),
        out,
        finite,
    )
    return finite


def _pack(index: int, scenario: Scenario, model: VehicleModel) -> _Case:
    """A case's constants, branches, start state and command changes for the kernel."""
    plan = fused.plan(model, scenario.dt)  # the scalar loop's constants, the same floats
    chassis = [getattr(plan, name) for name in batch_kernel.CHASSIS]
    linear, holds, transfer, lateral = (int(getattr(plan, name)) for name in batch_kernel.FLAGS)
    body = (scenario.initial_u, scenario.initial_v, scenario.initial_r)
    state = initial_state(model, *body, steering_angle=scenario.commands(0).steering_angle)
    changes, values = [], []
    for k, cmd in scenario.iter_commands():
        changes.append(k)
        values.append((cmd.steering_angle, cmd.drive_torque, cmd.brake_torque))
    return _Case(
        index,
        chassis + _tyre(model.front) + _tyre(model.rear),
        (linear, holds, transfer, lateral),
        (*state.chassis, state.omega_front, state.omega_rear),
        changes,
        values,
        scenario.steps + 1,
    )


def _tyre(axle: Axle) -> list[float]:
    """A one-tyre brush axle's columns (:data:`~vehicle_sim.physics.batch_kernel.TYRE`)."""
    tyre = axle.tyre
    assert isinstance(tyre, BrushTyre)
    bp = tyre.params
    radius = tyre.radius
    return [radius, bp.v_eps, bp.c_z, bp.mu, 2.0 * bp.c_p, 2.0 * radius, axle.inertia,
            axle.rolling_resistance_offset]  # fmt: skip
