"""Session-wide test setup: keep any DDS traffic of the test session private and on loopback.

Set at import time, before any test module imports rclpy.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from vehicle_sim.dds import use_profile

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
# The test's own publishers and probes use the graph's Fast DDS profile, as the nodes do.
use_profile()
_first, _, _count = os.environ.get('VEHICLE_SIM_TEST_DOMAINS', '1:101').partition(':')
os.environ['ROS_DOMAIN_ID'] = os.environ.get('VEHICLE_SIM_TEST_DOMAIN_ID') or str(
    int(_first) + os.getpid() % int(_count)
)


@pytest.fixture(scope='session')
def repo_root() -> Path:
    """The repository root (the folder holding ``vsim``)."""
    return Path(__file__).resolve().parents[1]
