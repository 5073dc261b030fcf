"""Imported by the embedded cluster's fork server only (:mod:`.worker_start`): the server, and
so every worker it forks, takes SIGINT without acting on it.

Ctrl-C in a terminal reaches its whole foreground process group, the workers too. The sweep's
own process stops the cluster on it, workers included; a worker's own KeyboardInterrupt only
printed Dask's tracebacks over the terminal (two per worker). A handler that does nothing,
not ``SIG_IGN``: an ignored signal would stay ignored in what a worker runs (``exec`` keeps
``SIG_IGN``, e.g. the graph engine's ``vehicle-sim run``), a handler does not.
"""

from __future__ import annotations

import signal
from types import FrameType


def _taken(signum: int, frame: FrameType | None) -> None:
    """SIGINT's handler: nothing (the sweep's own process stops the cluster)."""


signal.signal(signal.SIGINT, _taken)
