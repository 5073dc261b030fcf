"""The results table: one row per case, sorted by case id, as Parquet (``results.parquet``).

Columns: ``case_id``, ``case_key``, the swept keys (dotted names, in the sweep file's order),
``status``, ``error``, then the metrics in the order ``analyse`` prints them (first seen in
case order). A metric a case lacks is null. Written to a temporary file and renamed, so a
stopped sweep never leaves half a table.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from ..errors import BagError, OutputError
from .engines import LOST, ResultRow

FIXED = ('case_id', 'case_key')
STATUS = ('status', 'error')


def columns(rows: Sequence[Mapping[str, Any]], keys: Sequence[str]) -> list[str]:
    """The table's columns for ``rows`` (sorted by case id) with the swept ``keys``."""
    order = [*FIXED, *keys, *STATUS]
    seen = set(order)
    for r in rows:
        for name in r:
            if name not in seen:
                seen.add(name)
                order.append(name)
    return order


def to_table(rows: Iterable[Mapping[str, Any]], keys: Sequence[str]) -> pa.Table:
    """The rows as an Arrow table, sorted by case id, columns as :func:`columns`."""
    ordered = sorted(rows, key=lambda r: int(r['case_id']))
    names = columns(ordered, keys)
    data = {name: [r.get(name) for r in ordered] for name in names}
    return pa.table({name: pa.array(values) for name, values in data.items()})


def write(path: Path, rows: Iterable[Mapping[str, Any]], keys: Sequence[str]) -> pa.Table:
    """Write the table to ``path`` (atomically) and return it.

    Args:
        path: The Parquet file.
        rows: The rows.
        keys: The swept keys.

    Returns:
        The table written.

    Raises:
        OutputError: It cannot be written."""
    table = to_table(rows, keys)
    partial = path.with_name(f'.{path.name}.partial')
    try:
        pq.write_table(table, partial)
        os.replace(partial, path)
    except OSError as err:
        raise OutputError(f'{path}: cannot write the results: {err}') from err
    return table


def done_rows(path: Path, wanted: Mapping[int, str]) -> dict[int, ResultRow]:
    """The rows of an earlier run in ``path`` to keep: those whose case id and key are
    ``wanted``'s (id: key) and whose case did not get lost; {} when there is no table.

    Raises:
        BagError: ``path`` exists and is no Parquet table of a sweep."""
    if not path.exists():
        return {}
    try:
        old = pq.read_table(path).to_pylist()
    except (OSError, pa.ArrowException) as err:
        raise BagError(
            f'{path}: not a sweep results table ({err}); remove it or give another --out'
        ) from err
    kept = {}
    for r in old:
        case_id = r.get('case_id')
        if case_id in wanted and r.get('case_key') == wanted[case_id] and r.get('status') != LOST:
            kept[case_id] = r
    return kept
