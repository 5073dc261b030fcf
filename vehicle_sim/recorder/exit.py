"""How a recorder process ends: its bag finalized, the first failure said (no ROS)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from vehicle_sim.errors import BagError


def destroy(node: Any, code: int, say: Callable[[str], None]) -> int:
    """Destroy the recorder ``node`` (finalizing its bag) unless None.

    Args:
        node: The recorder node (None: none was made).
        code: The exit code so far (non-zero: a failure was said already).
        say: Says the text of an ``error:`` line.

    Returns:
        ``code``, or 1 when finalizing failed: said unless ``code`` said a failure already
        (after a failed write, closing fails too: the first one counts)."""
    if node is not None:
        try:
            node.destroy_node()
        except BagError as err:
            if not code:
                say(f'recorder: {err}')
                return 1
    return code
