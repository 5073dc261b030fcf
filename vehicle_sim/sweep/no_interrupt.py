"""Imported by the embedded cluster's fork server only (:mod:`.worker_start`): the server, and
so every worker it forks, ignores SIGINT.

Ctrl-C in a terminal reaches its whole foreground process group, the workers too. The sweep's
own process stops the cluster on it, workers included; a worker's own KeyboardInterrupt only
printed Dask's tracebacks over the terminal (two per worker).
"""

from __future__ import annotations

import signal

signal.signal(signal.SIGINT, signal.SIG_IGN)
