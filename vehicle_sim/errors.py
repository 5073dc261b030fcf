"""One exception type per boundary; the CLI turns each into an ``error: ...`` line."""


class VehicleSimError(Exception):
    """Base of every error this package reports to a user."""


class ParameterError(VehicleSimError):
    """A vehicle, tyre or node parameter is missing, of the wrong type or out of range."""


class ScenarioError(VehicleSimError):
    """A scenario file (or name) cannot be found, parsed or validated."""


class BagError(VehicleSimError):
    """A bag cannot be written, read, recovered or is missing what the analysis needs."""


class SimulationError(VehicleSimError):
    """A run produced a NaN or infinite value (the physics diverged): the message names the
    step, the sim time and the first non-finite quantity."""


class OutputError(VehicleSimError):
    """An output file the analysis writes (a figure, the report page) cannot be written."""
