"""The struct chunk reader returns mcap's own records, and refuses a cut chunk as mcap does."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Chunk
from mcap.stream_reader import CRCValidationError, StreamReader, breakup_chunk

from vehicle_sim.bag.chunks import breakup

RECORDED = Path(__file__).parents[1] / 'graph' / 'recorded' / 'recorded_0.mcap'


def _chunks() -> list[Chunk]:
    with RECORDED.open('rb') as stream:
        return [r for r in StreamReader(stream, emit_chunks=True).records if isinstance(r, Chunk)]


def test_the_sample_has_chunks() -> None:
    assert len(_chunks()) >= 1
    with RECORDED.open('rb') as stream:
        assert sum(1 for _ in make_reader(stream).iter_messages()) > 100


def test_every_record_of_every_chunk_is_mcap_s() -> None:
    for chunk in _chunks():
        assert breakup(chunk) == breakup_chunk(chunk, validate_crc=True)


def _uncompressed(chunk: Chunk, data: bytes) -> Chunk:
    return dataclasses.replace(
        chunk, compression='', data=data, uncompressed_size=len(data), uncompressed_crc=0
    )


@pytest.mark.parametrize('cut', [1, 8, 30])
def test_a_cut_chunk_is_an_error(cut: int) -> None:
    chunk = _chunks()[0]
    whole = breakup(chunk)
    content = b''.join(_record_bytes(r) for r in whole)
    assert breakup(_uncompressed(chunk, content)) == whole
    with pytest.raises(McapError):
        breakup(_uncompressed(chunk, content[:-cut]))


def test_a_damaged_crc_is_an_error() -> None:
    chunk = _chunks()[0]
    with pytest.raises(CRCValidationError):
        breakup(dataclasses.replace(chunk, uncompressed_crc=chunk.uncompressed_crc ^ 1))


def _record_bytes(record: object) -> bytes:
    from mcap.data_stream import RecordBuilder

    builder = RecordBuilder()
    record.write(builder)  # type: ignore[attr-defined]
    return bytes(builder.end())
