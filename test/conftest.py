"""Session-wide test setup: keep any DDS traffic of the test session private and on loopback.

Set at import time, before any test module imports rclpy.
"""

from __future__ import annotations

import os
import socket
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
import tiers

from vehicle_sim.graph.dds import use_profile
from vehicle_sim.graph.domain import TEST_DOMAINS

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
# The test's own publishers and probes use the graph's Fast DDS profile, as the nodes do.
use_profile()
_DEFAULT_RANGE = f'{TEST_DOMAINS.start}:{len(TEST_DOMAINS)}'
_first, _, _count = os.environ.get('VEHICLE_SIM_TEST_DOMAINS', _DEFAULT_RANGE).partition(':')
os.environ['ROS_DOMAIN_ID'] = os.environ.get('VEHICLE_SIM_TEST_DOMAIN_ID') or str(
    int(_first) + os.getpid() % int(_count)
)


def pytest_configure(config: pytest.Config) -> None:
    """Check the tiers: a test not marked ``graph`` that starts DDS or a node fails by name."""
    tiers.register(config)


@pytest.fixture(scope='session')
def repo_root() -> Path:
    """The repository root (the folder holding ``vsim``)."""
    return Path(__file__).resolve().parents[1]


@pytest.fixture
def read_only_dir(tmp_path: Path) -> Iterator[Path]:
    """An empty read-only mount (a tmpfs mounted ro): root ignores permission bits, not this."""
    path = tmp_path / 'ro'
    path.mkdir()
    mounted = subprocess.run(
        ['mount', '-t', 'tmpfs', '-o', 'ro,size=64k', 'tmpfs', str(path)], capture_output=True
    )
    if mounted.returncode != 0:
        pytest.skip(f'cannot mount a read-only tmpfs: {mounted.stderr.decode().strip()}')
    try:
        yield path
    finally:
        subprocess.run(['umount', str(path)], check=True)


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """A 256 KiB tmpfs (about 3 s of odometry at 100 Hz uncompressed, a second or two of a
    compressed bag) for a disk that fills; it needs root, as CI has; unmounted after."""
    mount = tmp_path / 'disk'
    mount.mkdir()
    subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=256k', 'tmpfs', str(mount)], check=True)
    try:
        yield mount
    finally:
        subprocess.run(['umount', str(mount)], check=True)


@pytest.fixture
def held_port() -> Iterator[int]:
    """A port another program listens on (127.0.0.1, the bridge's interface)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as held:
        held.bind(('127.0.0.1', 0))
        held.listen()
        yield held.getsockname()[1]
