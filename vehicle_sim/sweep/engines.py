"""Blocks of cases, the tasks the Dask workers run, and the rows they give back.

A row is a mapping: ``case_id``, ``case_key``, every swept key under its dotted name,
``status`` (:data:`OK`, :data:`FAILED`: the case's scenario or run failed, :data:`LOST`: its
worker died) and ``error`` (the error text, '' when ok), then every metric ``analyse`` prints
of the run under its printed name (:func:`metric_column`). A failed case is a row: a block
never raises for a case.
"""

from __future__ import annotations

import importlib
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import VehicleSimError
from .choices import ENGINES
from .measure import Row
from .spec import Base, Case

OK, FAILED, LOST = 'ok', 'failed', 'lost'
ResultRow = dict[str, Any]


@dataclass(frozen=True)
class Block:
    """A task: cases of one sweep for one engine; ``domains`` the ROS domains a graph case
    may reserve (range start, stop)."""

    engine: str
    base: Base
    cases: tuple[Case, ...]
    domains: tuple[int, int] = (0, 0)


def run_block(block: Block) -> list[ResultRow]:
    """The rows of the block's cases, in its order, by its engine (imported here: the worker's
    first block of an engine imports it)."""
    module = importlib.import_module(ENGINES[block.engine])
    rows: list[ResultRow] = module.run_block(block)
    return rows


def row(case: Case, status: str, error: str = '', metrics: Sequence[Row] = ()) -> ResultRow:
    """A case's row (see the module's docstring).

    Args:
        case: The case.
        status: OK, FAILED or LOST.
        error: The error text ('' when ok).
        metrics: What ``analyse`` prints of its run.

    Returns:
        The row."""
    out: ResultRow = {'case_id': case.case_id, 'case_key': case.key}
    out.update(case.overrides)
    out.update(status=status, error=error)
    swept = {key for key, _ in case.overrides}
    out.update((metric_column(name, swept), value) for name, value, _ in metrics)
    return out


def metric_column(name: str, swept: Collection[str]) -> str:
    """A metric's column: its printed name, ``metric.<name>`` if a swept key has that name
    (``duration``: the swept value is the input, the metric what the run measured)."""
    return f'metric.{name}' if name in swept else name


def error_text(err: BaseException) -> str:
    """An error as a row holds it: its message, and its type unless it is one of ours."""
    return str(err) if isinstance(err, VehicleSimError) else f'{type(err).__name__}: {err}'


def lost_rows(block: Block, err: BaseException) -> list[ResultRow]:
    """Rows for the cases of a block whose task failed as a whole (its worker died)."""
    return [
        row(case, LOST, f'the worker running it failed: {error_text(err)}') for case in block.cases
    ]
