"""What the launcher tells the node processes it starts (environment variable names)."""

from __future__ import annotations

# The launcher's pid: a node started by ``vehicle-sim`` stops when that process dies.
LAUNCHER_PID_ENV = 'VEHICLE_SIM_LAUNCHER_PID'
