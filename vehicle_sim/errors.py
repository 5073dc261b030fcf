"""One exception type per boundary; the CLI turns each into an ``error: ...`` line."""

import reprlib


class VehicleSimError(Exception):
    """Base of every error this package reports to a user."""


class ParameterError(VehicleSimError):
    """A vehicle, tyre or node parameter is missing, of the wrong type or out of range."""


class ScenarioError(VehicleSimError):
    """A scenario file (or name) cannot be found, parsed or validated."""


class BagError(VehicleSimError):
    """A recording (a bag, a runner CSV or its run info) cannot be written, read or recovered,
    or is malformed (a required topic or column missing, a message that does not decode)."""


class BagWriteError(BagError):
    """Writing a recording failed (a full disk, an I/O error): the work failed, not its input;
    what was there before is left as it was."""


class AnalysisError(VehicleSimError):
    """A run that was read cannot be analysed as asked: no finite sample, two runs that do not
    overlap, a manoeuvre the run does not contain, or analysis arguments out of range."""


class SimulationError(VehicleSimError):
    """A run produced a NaN or infinite value (the physics diverged): the message names the
    step, the sim time and the first non-finite quantity."""


class OutputError(VehicleSimError):
    """An output file the analysis writes (a figure, the report page) cannot be written."""


class LaunchError(VehicleSimError):
    """A node of the graph failed; the message names it, its exit code and its stderr tail
    (``node`` and ``code`` too: '' and None for a failure of no node). Raised by
    :mod:`vehicle_sim.launcher`."""

    def __init__(self, message: str, node: str = '', code: int | None = None) -> None:
        super().__init__(message)
        self.node, self.code = node, code


# What a message shows of a value read from a file: a file's value can be megabytes long, a
# 400-digit number or, through YAML aliases, a structure of billions of elements.
MAX_SHOWN_CHARS = 80
_SHOWN = reprlib.Repr()
_SHOWN.maxlevel = 3
_SHOWN.maxlist = _SHOWN.maxtuple = _SHOWN.maxset = _SHOWN.maxdict = 4
_SHOWN.maxstring = _SHOWN.maxlong = _SHOWN.maxother = 40


def shown(value: object) -> str:
    """``repr(value)`` as an error message shows it: at most :data:`MAX_SHOWN_CHARS`
    characters (long strings, numbers and collections cut with ``...``), in bounded time."""
    text = _SHOWN.repr(value)
    if len(text) > MAX_SHOWN_CHARS:
        return f'{text[: MAX_SHOWN_CHARS - 3]}...'
    return text
