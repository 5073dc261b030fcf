"""The graph's Fast DDS profile (``fastdds.xml`` beside this module) and how nodes load it.

rmw_fastrtps reads the profile file named by ``FASTRTPS_DEFAULT_PROFILES_FILE`` when rclpy is
initialised, so every entry point calls :func:`use_profile` before ``rclpy.init()``. A file the
user already named (under that name or Fast DDS 3's ``FASTDDS_DEFAULT_PROFILES_FILE``) wins.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from pathlib import Path

PROFILE = Path(__file__).with_name('fastdds.xml')
PROFILE_VARIABLES = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')


def use_profile(env: MutableMapping[str, str] | None = None) -> None:
    """Name the graph's profile in ``env`` (default: this process) unless one is named."""
    target = os.environ if env is None else env
    if not any(target.get(name) for name in PROFILE_VARIABLES):
        target[PROFILE_VARIABLES[0]] = str(PROFILE)
