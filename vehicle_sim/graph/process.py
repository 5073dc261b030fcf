"""What the launcher tells the node processes it starts (environment variable names)."""

from __future__ import annotations

# The launcher's pid: a node started by ``vehicle-sim`` stops when that process dies.
LAUNCHER_PID_ENV = 'VEHICLE_SIM_LAUNCHER_PID'

# With ``--recorder piped`` the tyres hand their recorded topics to the recorder through streams
# (vehicle_sim.recorder.tyre_stream): each tyre's parameter naming its stream, and the key of the
# recorder's parameters file (no ROS parameter) mapping each wheel to its stream's name.
TYRE_STREAM_PARAM = 'record_stream'
TYRE_STREAMS_KEY = 'tyre_streams'
