"""A run's figures drawn on worker processes, the import of matplotlib overlapped with reading
the run.

:class:`FigurePool` forks one worker as soon as it is made, after importing NumPy (which both
sides need) and before the caller imports the bag readers or anything else: the worker imports
matplotlib and the figures' module while the caller reads the bag. When the series arrives
(one message over a socket pair), the worker forks the other workers, which start with
matplotlib imported and the series in memory; each draws its share of the figures
(:func:`vehicle_sim.analysis.figure_specs.split`) and answers on its own socket. Every figure
is drawn by the same code as in one process (:func:`vehicle_sim.analysis.plots.draw`), so the
files are the same bytes.

The workers are one process group of their own: a terminal's Ctrl-C does not reach them (the
caller's KeyboardInterrupt closes the pool), a failure in one comes back as one OutputError,
and a closed pool leaves no process behind: the first worker waits for the others before it
exits, and the pool waits for it (or, when it has no work, kills the group). A worker that
loses its caller reads the end of its socket and exits. One pool draws one run's figures.
"""

from __future__ import annotations

import contextlib
import gc
import os
import pickle
import select
import signal
import socket
import struct
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

from vehicle_sim.analysis import figure_specs
from vehicle_sim.errors import OutputError, ParameterError

if TYPE_CHECKING:
    from vehicle_sim.analysis.timeseries import TimeSeries

_HEADER = struct.Struct('<Q')  # a message: its length [bytes], then its pickle
MAX_WORKERS = len(figure_specs.FIGURES) + 2  # one per figure at most


def worker_count(jobs: int) -> int:
    """How many processes draw the figures for ``--jobs`` ``jobs`` (0: one per usable CPU; 1:
    this process alone), at most :data:`MAX_WORKERS`.

    Raises:
        ParameterError: ``jobs`` is negative."""
    if jobs < 0:
        raise ParameterError(f'--jobs {jobs}: must be >= 0 (0: one per CPU, 1: no worker)')
    if jobs == 0:
        jobs = len(os.sched_getaffinity(0)) if hasattr(os, 'sched_getaffinity') else 1
    return max(1, min(jobs, MAX_WORKERS))


def _send(sock: socket.socket, message: object) -> None:
    data = pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL)
    sock.sendall(_HEADER.pack(len(data)))
    sock.sendall(data)


def _read(sock: socket.socket, size: int) -> bytes:
    """Exactly ``size`` bytes; EOFError if the other end closed first."""
    chunks, left = [], size
    while left:
        chunk = sock.recv(min(left, 1 << 20))
        if not chunk:
            raise EOFError
        chunks.append(chunk)
        left -= len(chunk)
    return b''.join(chunks)


def _receive(sock: socket.socket) -> Any:
    (size,) = _HEADER.unpack(_read(sock, _HEADER.size))
    return pickle.loads(_read(sock, size))


def _draw_share(
    columns: dict[str, Any], source: str, out: str, share: list[str]
) -> tuple[Any, ...]:
    """The answer of one worker: ('ok', {name: path}, CPU [s] of this process so far) or
    ('error', message)."""
    from vehicle_sim.analysis import plots
    from vehicle_sim.analysis.timeseries import TimeSeries

    runs = [(TimeSeries(columns, source), '')]
    done: dict[str, str] = {}
    for name in share:
        try:
            done[name] = str(plots.draw(runs, name, Path(out)))
        except OutputError as err:
            return ('error', str(err))
        except Exception as err:
            return ('error', f'{Path(out) / name}.png: cannot draw figure: {err!r}')
    return ('ok', done, time.process_time())


def _build_pages(plots: Any, sock: socket.socket, workers: int) -> None:
    """This process' page of each layout a full run's figures use
    (:func:`vehicle_sim.analysis.plots.reused_page`), built and laid out once: the data-free
    part of drawing (the pages, the fonts found and loaded, their texts measured), which the
    workers forked later start with. The pages of a layout every worker draws on are built
    whatever happens (built here once, not in each worker: as much CPU spared as they take,
    for no later finish); the others, each worker's next in turn, until the series is there to
    be read on ``sock`` (a page not built yet is built when it is first drawn; a page is
    cleared before it is drawn on)."""
    from vehicle_sim.analysis import render

    shares = figure_specs.split(figure_specs.names([{'u', 'v', 'x', 'y'}]), workers)
    common = set.intersection(*({figure_specs.layout(n) for n in share} for share in shares))
    order = [share[i] for i in range(max(map(len, shares))) for share in shares if i < len(share)]
    order.sort(key=lambda name: figure_specs.layout(name) not in common)  # stable: common first
    built = set()
    for name in order:
        if figure_specs.layout(name) in built:
            continue
        if figure_specs.layout(name) not in common and select.select([sock], [], [], 0.0)[0]:
            break
        render.arrange(plots.reused_page(name))
        built.add(figure_specs.layout(name))


def _lighter_matplotlib() -> None:
    """Import matplotlib without building the docstrings of its artists' ``set`` methods, and
    without its 3D axes.

    Each Artist class documents its settable properties at import (``matplotlib.artist.kwdoc``
    for every subclass and every ``%(Name:kwdoc)s`` substitution): about a quarter of the
    import's CPU (measured), for docstrings a worker that draws and exits never reads. The
    drawing does not call it, so the figures are the same bytes. ``matplotlib.projections``
    imports ``mpl_toolkits.mplot3d`` (another tenth of the import, measured) and registers its
    Axes3D only if that import succeeds: here it does not (the figures are 2D), and the
    warning it gives then is silenced."""
    import matplotlib.artist

    matplotlib.artist.kwdoc = _no_kwdoc
    blocked = _MPLOT3D not in sys.modules
    if blocked:
        sys.modules[_MPLOT3D] = None  # type: ignore[assignment]  # its import: ImportError
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings('ignore', 'Unable to import Axes3D', UserWarning)
            import matplotlib.projections
    finally:
        if blocked:
            del sys.modules[_MPLOT3D]


_MPLOT3D = 'mpl_toolkits.mplot3d'


def _no_kwdoc(artist: object) -> str:
    """The figure worker's ``matplotlib.artist.kwdoc``: no property table."""
    return ''


def _worker(socks: list[socket.socket]) -> None:
    """The first worker: import, build the pages, wait for the series, fork the others, draw,
    wait for them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    failed = ''
    try:
        _lighter_matplotlib()
        from vehicle_sim.analysis import plots

        _build_pages(plots, socks[0], len(socks))
    except Exception as err:  # e.g. matplotlib missing: the caller's error line says so
        failed = f'cannot draw the figures: {err!r}'
    imported = time.process_time()
    try:
        columns, source, out, shares = _receive(socks[0])
    except EOFError:  # the caller closed the pool without work
        return
    if failed:
        _send(socks[0], ('error', f'{out}: {failed}'))
        return
    children = []
    for k in range(1, len(socks)):
        pid = os.fork()
        if pid == 0:
            try:
                for j, other in enumerate(socks):  # the first's own: its end reads as its end
                    if j != k:
                        other.close()
                _send(socks[k], _draw_share(columns, source, out, shares[k]))
            finally:
                os._exit(0)
        children.append(pid)
        socks[k].close()
    try:
        answer = _draw_share(columns, source, out, shares[0])
        _send(socks[0], (*answer, imported) if answer[0] == 'ok' else answer)
    finally:
        for pid in children:
            os.waitpid(pid, 0)


def _run_worker(socks: list[socket.socket]) -> None:
    """The forked process' whole life: :func:`_worker`, then exit without the caller's exit
    handlers and without a traceback (the caller's error line names a worker that ended)."""
    code = 1
    try:
        os.setpgid(0, 0)
        # No cyclic garbage collection: a worker imports matplotlib, draws a few figures and
        # exits, so the collector's passes over every object (about a sixth of the import's
        # and a fifth of the drawing's CPU, measured) free nothing it needs before its exit.
        gc.disable()
        _worker(socks)
        code = 0
    finally:  # exits before an exception could print its traceback
        with contextlib.suppress(Exception):
            sys.stderr.flush()
        os._exit(code)


class FigurePool:
    """The workers that draw one run's figures (a context manager; :meth:`close` safe to call
    twice). ``workers`` 1, or a platform without ``fork``: no process, :meth:`plot_all`
    draws here."""

    def __init__(self, workers: int) -> None:
        """Fork the first worker now (``workers`` > 1), before the caller's heavy imports."""
        self.workers = workers
        self._socks: list[socket.socket] = []
        self._pid: int | None = None
        self._used = False
        # per worker, once drawn: CPU [s] of its import (0 but the first) and of its drawing
        self.cpu: list[tuple[float, float]] = []
        if workers > 1 and hasattr(os, 'fork'):
            self._start()

    def _start(self) -> None:
        # Both sides need NumPy: imported once, here, rather than by each process after the
        # fork (about 0.1 s of CPU; the worker's share of the import is then matplotlib's).
        import numpy

        del numpy

        pairs = [socket.socketpair() for _ in range(self.workers)]
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()  # not written twice by the child
        pid = os.fork()
        if pid == 0:
            for ours, _ in pairs:
                ours.close()
            _run_worker([theirs for _, theirs in pairs])
        with contextlib.suppress(OSError):  # also done by the child: whichever runs first
            os.setpgid(pid, pid)
        for _, theirs in pairs:
            theirs.close()
        self._socks = [ours for ours, _ in pairs]
        self._pid = pid

    @property
    def parallel(self) -> bool:
        """Whether the figures are drawn by worker processes."""
        return self._pid is not None

    def plot_all(self, ts: TimeSeries, out_dir: str | Path) -> list[Path]:
        """Every figure of one run as ``<out_dir>/<name>.png``, as
        :func:`vehicle_sim.analysis.plots.plot_all` draws them; returns the paths in its order.

        Args:
            ts: The run (resampled).
            out_dir: The figures' directory (created if missing).

        Returns:
            The paths written.

        Raises:
            OutputError: A figure cannot be drawn or written, or a worker ended without
                answering."""
        return self.start(ts, out_dir)()

    def start(self, ts: TimeSeries, out_dir: str | Path) -> Callable[[], list[Path]]:
        """Hand every figure of one run to the workers (:meth:`plot_all`) and return at once:
        the caller works on while they draw, then calls what this returns, which waits for
        them and returns the paths (or raises :meth:`plot_all`'s OutputError). Without
        workers the figures are drawn here first.

        Args:
            ts: The run (resampled).
            out_dir: The figures' directory (created if missing).

        Returns:
            What waits for the figures and returns their paths."""
        if not self.parallel or self._used:
            from vehicle_sim.analysis import plots

            paths = plots.plot_all(ts, out_dir)
            return lambda: paths
        self._used = True
        out = figure_specs.make_out_dir(out_dir)
        names = figure_specs.names([ts])
        shares = figure_specs.split(names, len(self._socks))
        needed = {'t', *(c for name in names for c in figure_specs.columns(name))}
        columns = {c: ts[c] for c in ts if c in needed}
        try:
            _send(self._socks[0], (columns, ts.source, str(out), shares))
        except OSError as err:
            raise OutputError(f'{out}: the figure workers ended before drawing: {err}') from err
        return lambda: self._answers(out, names, shares)

    def _answers(self, out: Path, names: list[str], shares: list[list[str]]) -> list[Path]:
        """Every worker's answer: the paths in ``names``' order, or the first error."""
        done: dict[str, str] = {}
        errors = []
        for sock, share in zip(self._socks, shares, strict=True):  # every answer, then errors
            try:
                answer = _receive(sock)
            except (EOFError, OSError):
                errors.append(f'{out}: a figure worker ended without drawing {", ".join(share)}')
                continue
            if answer[0] == 'ok':
                done.update(answer[1])
                imported = answer[3] if len(answer) > 3 else 0.0
                self.cpu.append((imported, answer[2] - imported))
            else:
                errors.append(answer[1])
        if errors:
            raise OutputError(errors[0])
        return [Path(done[name]) for name in names]

    def close(self, *, kill: bool = False) -> None:
        """End the workers and wait for them: once they have answered, or at once (killed) if
        they were given no work or ``kill``."""
        for sock in self._socks:
            sock.close()
        self._socks = []
        pid, self._pid = self._pid, None
        if pid is None:
            return
        if kill or not self._used:
            with contextlib.suppress(OSError):
                os.killpg(pid, signal.SIGKILL)
        with contextlib.suppress(ChildProcessError):
            os.waitpid(pid, 0)
        with contextlib.suppress(OSError):  # a worker the first one left (it died first)
            os.killpg(pid, signal.SIGKILL)

    def __enter__(self) -> FigurePool:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close(kill=kind is not None)
