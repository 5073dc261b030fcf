"""The ``batch`` engine: a block's cases stepped by the batch engine,
``vehicle_sim.physics.batch.iter_batch(scenarios, *, vehicles) -> (index, SimResult |
SimulationError)`` per case (what the scalar runner gives or raises), imported when a block
runs; each case is measured as it comes and its rows dropped (the next ones reuse their
memory)."""

from __future__ import annotations

import importlib
from typing import Any

from ..runner import SimResult
from . import cases, measure
from .engines import FAILED, OK, Block, ResultRow, error_text, row

BATCH_MODULE = 'vehicle_sim.physics.batch'


def run_block(block: Block) -> list[ResultRow]:
    """The block's cases built one by one (a bad one is a failed row), the others run by the
    batch engine and each measured as it comes."""
    rows: dict[int, ResultRow] = {}
    built: list[tuple[Any, cases.Built]] = []
    for case in block.cases:
        try:
            built.append((case, cases.build(block.base, case)))
        except Exception as err:  # any failure of a case is its row
            rows[case.case_id] = row(case, FAILED, error_text(err))
    if built:
        try:
            batch = importlib.import_module(BATCH_MODULE)
            outcomes = batch.iter_batch(
                [b.scenario for _, b in built], vehicles=[b.vehicle for _, b in built]
            )
            for i, result in outcomes:
                case, b = built[i]
                rows[case.case_id] = _measured(case, b, result)
        except Exception as err:  # the batch failed: the row of each case it had not answered
            for case, _ in built:
                rows.setdefault(case.case_id, row(case, FAILED, error_text(err)))
    return [rows[case.case_id] for case in block.cases]


def _measured(case: Any, built: cases.Built, result: object) -> ResultRow:
    """The row of one batch element: its metrics, or its error."""
    if not isinstance(result, SimResult):
        return row(
            case, FAILED, error_text(result) if isinstance(result, BaseException) else repr(result)
        )
    try:
        return row(case, OK, metrics=measure.of_result(result, built.run_info))
    except Exception as err:  # any failure of a case is its row
        return row(case, FAILED, error_text(err))
