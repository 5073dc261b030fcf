"""The ``inprocess`` engine: each case through the scalar in-process runner, no bag."""

from __future__ import annotations

from .. import runner
from . import cases, measure
from .engines import FAILED, OK, Block, ResultRow, error_text, row


def run_block(block: Block) -> list[ResultRow]:
    """Each case of the block run by :func:`vehicle_sim.runner.run` and measured."""
    out = []
    for case in block.cases:
        try:
            built = cases.build(block.base, case)
            result = runner.run(built.scenario, built.vehicle)
            out.append(row(case, OK, metrics=measure.of_result(result, built.run_info)))
        except Exception as err:  # any failure of a case is its row
            out.append(row(case, FAILED, error_text(err)))
    return out
