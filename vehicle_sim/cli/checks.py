"""Options shared by commands, and checks of options made before a command does any work."""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Callable
from pathlib import Path

from .. import ros_names
from ..bag.output import MAX_SPLIT_BYTES, MIN_SPLIT_BYTES, output_path_problem
from ..errors import VehicleSimError, shown
from ..graph import limits


class UsageError(VehicleSimError):
    """An option names something the command cannot use (an output path it cannot write)."""


def add_vehicle_option(parser: argparse.ArgumentParser) -> None:
    """``--vehicle PRESET|FILE``: run the scenario with another vehicle."""
    parser.add_argument(
        '--vehicle',
        type=vehicle_ref,
        metavar='PRESET|FILE',
        help="vehicle preset or params file instead of the scenario's own",
    )


def add_cluster_options(parser: argparse.ArgumentParser, runs: str) -> None:
    """``--jobs N | --scheduler ADDRESS``: where ``runs`` go on the sweep engine (Dask)."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        '--jobs',
        type=int,
        default=None,
        metavar='N',
        help=f'{runs}: worker processes of the embedded Dask cluster, >= 0 (default and 0: one '
        'per core; 1: in this process, no cluster); the same output for any N',
    )
    where.add_argument(
        '--scheduler',
        metavar='ADDRESS',
        default=None,
        help=f'{runs}: a running Dask scheduler (tcp://HOST:8786) instead of the embedded cluster',
    )


def vehicle_ref(text: str) -> str:
    """argparse type of ``--vehicle``: a preset name or a file, not empty (an empty value read
    as 'not given' ran the scenario's own vehicle without a word)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f'{text!r}: must name a vehicle preset or params file')
    return text


def split_size(text: str) -> int:
    """argparse type of --max-bag-size: 0 (no split) or at least MIN_SPLIT_BYTES bytes."""
    try:
        size = int(text)
    except ValueError:
        size = -1
    if size != 0 and not MIN_SPLIT_BYTES <= size <= MAX_SPLIT_BYTES:
        raise argparse.ArgumentTypeError(
            f'{shown(text)}: must be 0 (no split) or an integer in [{MIN_SPLIT_BYTES}, '
            f'{MAX_SPLIT_BYTES}] bytes'
        )
    return size


def in_range(limit: limits.Range) -> Callable[[str], float]:
    """argparse type of an option the nodes take as a parameter: a number in ``limit``, the
    range the node checks it against (:mod:`vehicle_sim.graph.limits`), checked at parse time
    so that nothing starts with a value a node would refuse."""

    def parse(text: str) -> float:
        try:
            value: float = int(text) if limit.integer else float(text)
        except ValueError:
            value = math.nan
        if not limit.allows(value):
            raise argparse.ArgumentTypeError(f'{text!r}: must be {limit.allowed}')
        return value

    return parse


def node_name(text: str) -> str:
    """argparse type of a ROS node name (:func:`vehicle_sim.ros_names.is_node_name`)."""
    if not ros_names.is_node_name(text):
        raise argparse.ArgumentTypeError(
            f'{text!r}: must be a ROS node name ({ros_names.NODE_NAME_RULE})'
        )
    return text


def controller_name(text: str) -> str:
    """argparse type of a synchronous controller's node name: a ROS node name that is none of
    the graph's own (:func:`vehicle_sim.ros_names.controller_name_problem`)."""
    node_name(text)
    problem = ros_names.controller_name_problem(text)
    if problem:
        raise argparse.ArgumentTypeError(f'{text!r}: {problem}')
    return text


def topic_regex(text: str) -> str:
    """argparse type of a recorder topic filter: a valid regular expression (``re.search``)."""
    try:
        limits.topic_filter(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from err
    return text


def output_path(text: str) -> Path:
    """argparse type of every option that names a file or folder to write (``--bag``,
    ``--csv``, ``--out``, ``--plot``): :func:`~vehicle_sim.bag.output.output_path_problem`."""
    problem = output_path_problem(text)
    if problem:
        raise argparse.ArgumentTypeError(f'{text!r}: {problem}')
    return Path(text)


def writable_file(path: Path, option: str) -> Path:
    """``path`` if a file can be written there (its folder is created); UsageError otherwise."""
    if path.is_dir():
        raise UsageError(f'{option} {path}: is a directory; give a file name')
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        reason = 'a file is in the way' if isinstance(err, FileExistsError) else err.strerror
        raise UsageError(f'{option} {path}: cannot create folder {path.parent}: {reason}') from err
    # os.access reports a read-only mount even for root, which ignores the permission bits.
    target = path if path.exists() else path.parent
    if not os.access(target, os.W_OK):
        raise UsageError(f'{option} {path}: not writable (read-only or no permission)')
    return path


def positive(value: float | None, option: str, unit: str = '') -> None:
    """UsageError unless ``value`` (of ``option``, in ``unit``) is None or finite and > 0.

    Args:
        value: The option's value, or None.
        option: The option's name, e.g. ``--mu``.
        unit: Its unit, named in the message.

    Raises:
        UsageError: ``value`` is not None, finite and > 0."""
    if value is not None and not 0.0 < value < math.inf:
        raise UsageError(f'{option} must be a finite number > 0{unit}, got {value}')
