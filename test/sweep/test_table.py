from __future__ import annotations

from pathlib import Path

import pyarrow.parquet as pq
import pytest

from vehicle_sim.errors import BagError
from vehicle_sim.sweep import table
from vehicle_sim.sweep.engines import FAILED, LOST, OK

ROWS = [
    {'case_id': 2, 'case_key': 'c', 'mass': 3.0, 'status': OK, 'error': '', 'a': 1.5, 'b': True},
    {'case_id': 0, 'case_key': 'a', 'mass': 1.0, 'status': FAILED, 'error': 'bad mass'},
    {'case_id': 1, 'case_key': 'b', 'mass': 2.0, 'status': LOST, 'error': 'worker died'},
]


def test_the_table_is_sorted_by_case_with_the_keys_then_the_metrics(tmp_path: Path) -> None:
    written = table.write(tmp_path / 'r.parquet', ROWS, ['mass'])
    read = pq.read_table(tmp_path / 'r.parquet')
    assert read.equals(written)
    assert read.column_names == ['case_id', 'case_key', 'mass', 'status', 'error', 'a', 'b']
    assert read.column('case_id').to_pylist() == [0, 1, 2]
    assert read.column('a').to_pylist() == [None, None, 1.5]  # null where a case has none
    assert table.to_table(reversed(ROWS), ['mass']).equals(written)  # order-free


def test_a_rerun_keeps_the_rows_of_the_same_case_not_lost(tmp_path: Path) -> None:
    path = tmp_path / 'r.parquet'
    table.write(path, ROWS, ['mass'])
    kept = table.done_rows(path, {0: 'a', 1: 'b', 2: 'changed', 3: 'd'})
    assert list(kept) == [0]  # 1 was lost, 2 is another case now, 3 was never run
    assert kept[0] == {**ROWS[1], 'a': None, 'b': None}  # as read: its nulls too
    assert table.done_rows(tmp_path / 'none.parquet', {0: 'a'}) == {}


def test_a_file_that_is_no_table_is_refused(tmp_path: Path) -> None:
    path = tmp_path / 'results.parquet'
    path.write_text('not parquet')
    with pytest.raises(BagError, match='not a sweep results table'):
        table.done_rows(path, {0: 'a'})
