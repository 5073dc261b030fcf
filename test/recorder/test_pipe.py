"""The framing between a chassis and its recorder process (recorder/pipe.py), over real pipes.

What a writer frames comes out of the reader as the same (topic, bytes) in the same order,
however the stream is cut into reads; a stream that ends inside a frame is an error naming
what is kept; a frame of an unknown topic is refused; close flushes, is safe twice and ends
the pipe; a writer whose reader is gone gets BrokenPipeError.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import struct
from collections.abc import Iterator

import pytest
from hypothesis import given
from hypothesis import strategies as st

from vehicle_sim.errors import BagError
from vehicle_sim.recorder.pipe import (
    HEADER,
    NAMES_INDEX,
    PIPE_BYTES,
    FrameReader,
    FrameWriter,
    widen,
)

NAMES = ('/clock', '/vehicle/odometry', '/vehicle/front_tyre/force')


@pytest.fixture
def pipe() -> Iterator[tuple[int, int]]:
    read, write = os.pipe()
    yield read, write
    for fd in (read, write):
        with contextlib.suppress(OSError):  # closed by the test (the writer closes its end)
            os.close(fd)


def read_all(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 1 << 16):
        chunks.append(chunk)
    return b''.join(chunks)


def framed(messages: list[tuple[str, bytes]]) -> bytes:
    """The stream of ``messages`` by the definition of the framing (header, then payload)."""
    table = '\n'.join(NAMES).encode()
    out = HEADER.pack(NAMES_INDEX, len(table)) + table
    for topic, data in messages:
        out += struct.pack('<HI', NAMES.index(topic), len(data)) + data
    return out


MESSAGES = [('/clock', b'\x00\x01\x00\x00' + bytes(8)), ('/vehicle/odometry', bytes(range(200)))]


def test_the_stream_is_the_names_then_header_and_payload_per_message(
    pipe: tuple[int, int],
) -> None:
    read, write = pipe
    writer = FrameWriter(write, NAMES)
    for topic, data in MESSAGES:
        writer.put(topic, data)
    writer.close()
    stream = read_all(read)
    assert stream == framed(MESSAGES)
    assert writer.bytes_written == len(stream)


def test_nothing_is_written_before_a_flush(pipe: tuple[int, int]) -> None:
    read, write = pipe
    writer = FrameWriter(write, NAMES)
    writer.put('/clock', b'abcd')
    os.set_blocking(read, False)
    with pytest.raises(BlockingIOError):
        os.read(read, 10)
    writer.flush()
    assert os.read(read, 1 << 16) == framed([('/clock', b'abcd')])
    writer.close()


@given(
    messages=st.lists(
        st.tuples(st.sampled_from(NAMES), st.binary(max_size=300)), min_size=0, max_size=30
    ),
    cuts=st.lists(st.integers(min_value=0, max_value=5000), max_size=20),
)
def test_any_cut_of_the_stream_gives_the_messages_back_in_order(
    messages: list[tuple[str, bytes]], cuts: list[int]
) -> None:
    stream = framed(messages)
    bounds = sorted({0, len(stream), *(c % (len(stream) + 1) for c in cuts)})
    reader = FrameReader()
    got = []
    for start, end in zip(bounds, bounds[1:], strict=False):
        got += reader.feed(stream[start:end])
    reader.finish()
    assert got == messages
    assert reader.names == NAMES
    assert reader.pending() == 0


def test_one_byte_at_a_time() -> None:
    stream = framed(MESSAGES)
    reader = FrameReader()
    got = [m for i in range(len(stream)) for m in reader.feed(stream[i : i + 1])]
    assert got == MESSAGES


@pytest.mark.parametrize('kept', [1, HEADER.size + 3, len(framed(MESSAGES)) - 1])
def test_a_stream_ending_inside_a_frame_is_an_error_after_the_whole_frames(kept: int) -> None:
    stream = framed(MESSAGES)[:kept]
    reader = FrameReader()
    got = reader.feed(stream)
    whole = [m for m in MESSAGES if len(framed(MESSAGES[: MESSAGES.index(m) + 1])) <= kept]
    assert got == whole
    with pytest.raises(BagError, match=r'ended inside a frame \(\d+ bytes of it\)'):
        reader.finish()


def test_a_frame_of_an_unknown_topic_is_refused() -> None:
    reader = FrameReader()
    with pytest.raises(BagError, match='topic index 0 \\(no topic names yet\\)'):
        reader.feed(HEADER.pack(0, 0))
    reader = FrameReader()
    with pytest.raises(BagError, match=f'topic index 3 \\({len(NAMES)} topics\\)'):
        reader.feed(framed([]) + HEADER.pack(3, 0))


def test_close_flushes_ends_the_pipe_and_is_safe_twice(pipe: tuple[int, int]) -> None:
    read, write = pipe
    writer = FrameWriter(write, NAMES)
    writer.put('/vehicle/odometry', b'xyz')
    writer.close()
    writer.close()
    writer.flush()  # after close: nothing, no error
    assert read_all(read) == framed([('/vehicle/odometry', b'xyz')])  # and then the end
    with pytest.raises(OSError):
        os.fstat(write)


def test_a_writer_whose_reader_is_gone_gets_broken_pipe_and_closes(
    pipe: tuple[int, int],
) -> None:
    read, write = pipe
    os.close(read)
    writer = FrameWriter(write, NAMES)
    with pytest.raises(BrokenPipeError):
        writer.flush()
    writer.put('/clock', b'abcd')
    writer.close()  # what is left cannot go: no error


def test_a_large_buffer_goes_whole(pipe: tuple[int, int]) -> None:
    """More than the pipe holds: the write blocks until the reader took it (here in parts by
    a reader reading as it comes), and every byte arrives."""
    import threading

    read, write = pipe
    writer = FrameWriter(write, NAMES)
    big = bytes(range(256)) * 2000  # 512 kB, more than a default 64 KiB pipe
    writer.put('/vehicle/odometry', big)
    got: list[bytes] = []
    thread = threading.Thread(target=lambda: got.append(read_all(read)))
    thread.start()
    writer.close()
    thread.join(60.0)
    assert got == [framed([('/vehicle/odometry', big)])]


def test_widen_gives_the_pipe_the_buffer_it_says(pipe: tuple[int, int]) -> None:
    _, write = pipe
    size = widen(write)
    assert size == fcntl.fcntl(write, 1032)  # F_GETPIPE_SZ
    assert size >= PIPE_BYTES  # Linux rounds up to pages; pipe-max-size is 1 MiB by default
