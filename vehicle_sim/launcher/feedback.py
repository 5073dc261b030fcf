"""The live graph's status lines, from the progress lines its chassis prints
(:mod:`vehicle_sim.nodes.live_status`): sim time, real-time factor and speed every
``STATUS_PERIOD_S`` of wall time, and a warning instead when the asked rate was not kept."""

from __future__ import annotations

from pathlib import Path
from typing import TextIO

from ..nodes.live_status import STATUS_PERIOD_S, Progress, StatusMeter
from .commands import account_commands
from .watch import last_report


class LiveFeedback:
    """Reads the chassis' stdout log ``log`` (``progress`` lines) and writes ``live: ...`` status
    lines to ``out`` (None: nowhere); ``rate`` is the asked pacing (0: as fast as possible),
    ``label`` the command the lines name (``live``, ``drive``)."""

    def __init__(
        self,
        log: Path,
        rate: float,
        out: TextIO | None,
        period_s: float = STATUS_PERIOD_S,
        *,
        label: str = 'live',
    ) -> None:
        self.log, self.out, self.label = log, out, label
        self.meter = StatusMeter(rate, period_s)
        self.last: Progress | None = None

    def update(self) -> float | None:
        """Read the latest progress, write a status line when one is due; the sim time [s]
        reached (None before step 0), for the launcher's watch."""
        progress = last_report(self.log)
        if progress is None:
            return None
        if progress != self.last:
            self.last = progress
            status = self.meter.add(progress)
            if status is not None:
                self.say(f'{"warning: " if status.slow else ""}{status.text()}')
        return progress.sim_s

    def say(self, text: str) -> None:
        """Write ``<label>: <text>`` to ``out``; an ``out`` that cannot be written (the terminal or
        the reader gone) ends the lines."""
        if self.out is None:
            return
        try:
            print(f'{self.label}: {text}', file=self.out, flush=True)
        except (OSError, ValueError):  # the reader gone (a pipe), or the stream closed
            self.out = None

    def finish(self, bag: Path | None) -> float | None:
        """After the graph stopped: a warning for each command topic whose commands the bag
        lacks (:func:`.commands.account_commands`); the sim time [s] the chassis reported
        last (None: it never stepped)."""
        if bag is not None:
            for warning in account_commands(bag, self.log):
                self.say(f'warning: {warning}')
        self.update()
        return None if self.last is None else self.last.sim_s
