"""The reader thread of a recorder process fed framed messages (:mod:`.pipe`): the chassis'
pipe (:mod:`.pipe_recorder`) or a tyre's stream (:mod:`.tyre_stream`)."""

from __future__ import annotations

import os
import threading
from collections.abc import Sequence

from vehicle_sim.errors import BagError
from vehicle_sim.recorder.feed import Feed
from vehicle_sim.recorder.pipe import FrameReader

READ_BYTES = 1 << 16  # bytes asked for per read of the pipe


class PipeSource:
    """Reads the pipe ``fd`` on a thread into ``feed`` (messages of topics the feed does not
    record are dropped) until its end; ``ended`` is set then, ``error`` holds a failure."""

    def __init__(
        self, fd: int, reader: FrameReader, feed: Feed, *, label: str = 'recorder pipe'
    ) -> None:
        self._fd, self._reader, self._feed, self.label = fd, reader, feed, label
        self.ended = threading.Event()
        self.error: BagError | None = None
        self.messages = 0
        self._closed = False
        self._thread = threading.Thread(target=self._run, name='pipe', daemon=True)

    def start(self, first: Sequence[tuple[str, bytes]] = ()) -> None:
        """Hand in ``first`` (read with the names), then start reading."""
        self._put(first)
        self._thread.start()

    def _put(self, got: Sequence[tuple[str, bytes]]) -> None:
        if not self._closed:
            self._feed.put_many(got)  # what one read brought, at once
        self.messages += len(got)

    def _run(self) -> None:
        read, fd, feed = os.read, self._fd, self._reader.feed
        try:
            while chunk := read(fd, READ_BYTES):
                self._put(feed(chunk))
            self._reader.finish()
        except BagError as err:
            self.error = err if self.label == 'recorder pipe' else BagError(f'{self.label}: {err}')
        except OSError as err:
            self.error = BagError(f'{self.label}: cannot read: {err}')
        except Exception:
            if not self._closed:  # else the feed's node is gone: nothing to hand in
                raise
        finally:
            self.ended.set()
            self._wake()

    def _wake(self) -> None:
        """Wake the recorder's wait (once closed, its node may be gone: then nothing)."""
        try:
            self._feed.wake.trigger()
        except Exception:
            if not self._closed:
                raise

    def close(self) -> None:
        """Hand in nothing more: the recorder node (the feed's wake-up) is being destroyed;
        the thread reads on to the end of the pipe (the chassis then sees it gone)."""
        self._closed = True

    def join(self, timeout_s: float) -> None:
        """Wait up to ``timeout_s`` for the reader thread."""
        if self._thread.is_alive():
            self._thread.join(timeout_s)
