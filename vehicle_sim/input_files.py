"""The check every file the package reads passes first: it must be a regular file.

``open()`` of a FIFO waits for a writer, so a FIFO named as an input (a scenario, a CSV, a bag
file) would block forever; a device or a socket is no input either. Symlinks are followed.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import VehicleSimError

_KINDS = (
    (stat.S_ISDIR, 'a directory'),
    (stat.S_ISFIFO, 'a FIFO (named pipe)'),
    (stat.S_ISCHR, 'a character device'),
    (stat.S_ISBLK, 'a block device'),
    (stat.S_ISSOCK, 'a socket'),
)


def regular_file(path: str | Path, error: type[VehicleSimError], what: str) -> Path:
    """``path`` if it names a regular file; else ``error`` naming the file and what it is.

    Args:
        path: The file to read.
        error: The error type raised (the caller's boundary).
        what: What the file is, named in the message (``scenario file``).

    Returns:
        ``path`` as a Path.

    Raises:
        VehicleSimError: ``path`` does not exist or is no regular file (as ``error``)."""
    path = Path(path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError as err:
        raise error(f'{path}: no such {what}') from err
    except OSError as err:
        raise error(f'{path}: cannot read {what}: {err.strerror or err}') from err
    if not stat.S_ISREG(mode):
        kind = next((name for test, name in _KINDS if test(mode)), 'of another kind')
        raise error(f'{path}: cannot read {what}: it is {kind}; expected a regular file')
    return path
