"""Process launcher of the node graph: one OS process per node, clean shutdown, failure report.

Mirrors ``launch/vehicle_sim.launch.py`` (which needs ``ros2 launch``, not installable here).
Every child gets ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and a fresh ``ROS_DOMAIN_ID``
unless the user set them; ``network=True`` opts into network-wide discovery explicitly
(:mod:`.environment`).

Each node's stdout and stderr go to ``<log_dir>/<node>.stdout|.stderr`` (:mod:`.logs`), kept
after the run; its warnings and errors are also echoed to the launcher's stderr, prefixed with
its name (:mod:`.processes`). The children learn the launcher's pid (``LAUNCHER_PID_ENV``) and
stop when it dies, even by SIGKILL (``vehicle_sim.nodes.signals.die_with_launcher``).

Modules: :mod:`.nodes` (the node list and each node's command line), :mod:`.processes` (the
running graph), :mod:`.signals` (stop signals), :mod:`.environment`, :mod:`.logs`, and
:mod:`.run` (a scenario through the graph: the library side of ``vehicle-sim run``). The names
below are the launcher's interface, importable from the package.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .environment import free_domain, ros_environment
    from .logs import log_dir_for, ros_log_root
    from .nodes import NODE_MODULES, NodeSpec, command_line, graph_nodes, write_params_file
    from .processes import Graph, LaunchError
    from .signals import STOP_SIGNALS, Interrupted, StopSignals

# Each name's module, imported on first use (PEP 562): importing a light module of the package
# (``defaults``, ``signals``) then costs no YAML, numpy or parameter code, which the CLI's
# parser needs (its options' defaults) before any command runs.
_MODULES = {
    'free_domain': 'environment',
    'ros_environment': 'environment',
    'log_dir_for': 'logs',
    'ros_log_root': 'logs',
    'NODE_MODULES': 'nodes',
    'NodeSpec': 'nodes',
    'command_line': 'nodes',
    'graph_nodes': 'nodes',
    'write_params_file': 'nodes',
    'Graph': 'processes',
    'LaunchError': 'processes',
    'STOP_SIGNALS': 'signals',
    'Interrupted': 'signals',
    'StopSignals': 'signals',
}
__all__ = [
    'NODE_MODULES',
    'STOP_SIGNALS',
    'Graph',
    'Interrupted',
    'LaunchError',
    'NodeSpec',
    'StopSignals',
    'command_line',
    'free_domain',
    'graph_nodes',
    'log_dir_for',
    'ros_environment',
    'ros_log_root',
    'write_params_file',
]


def __getattr__(name: str) -> Any:
    """One of the names above, from its module (imported now if it was not)."""
    if name not in _MODULES:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    return getattr(importlib.import_module(f'.{_MODULES[name]}', __name__), name)


def __dir__() -> list[str]:
    return sorted({*globals(), *_MODULES})
