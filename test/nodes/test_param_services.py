"""The nodes answer rclpy's parameter services while they wait in their WaitSet loops.

The nodes don't spin an executor (see lockstep.py), so this is what makes ``ros2 param get`` /
``ros2 param list`` work on a running graph; the client here is rclpy's AsyncParameterClient,
which is what ``ros2 param`` uses.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from rcl_interfaces.msg import ParameterType
from rclpy.parameter_client import AsyncParameterClient

from .graph_helpers import DEADLINE_S, Probe, fresh_domain_id, reap, ros_env

pytestmark = pytest.mark.graph

PRESET = 'vehicle_sim/presets/ex4_car.yaml'

CASES = {
    # node name: (module, arguments, parameter, expected string value)
    'front_tyre': (
        'vehicle_sim.nodes.tyre',
        ['-r', '__node:=front_tyre', '-p', 'wheel:=front', '--params-file', PRESET],
        'wheel',
        'front',
    ),
    'player': (
        'scenario_player.player_node',
        ['-p', 'scenario:=ex4_braking'],
        'scenario',
        'ex4_braking',
    ),
    'recorder': ('vehicle_sim.recorder.node', ['-p', 'output:={tmp}/bag'], 'compression', None),
}


@pytest.mark.parametrize('name', sorted(CASES))
def test_parameter_services_answer(repo_root: Path, tmp_path: Path, name: str) -> None:
    module, args, parameter, expected = CASES[name]
    args = [a.replace('{tmp}', str(tmp_path)) for a in args]
    domain = fresh_domain_id()
    probe = Probe('param_probe', domain)
    proc = subprocess.Popen(
        [sys.executable, '-m', module, '--ros-args', *args],
        env=ros_env(domain), cwd=repo_root,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    try:
        client = AsyncParameterClient(probe.node, name)
        probe.spin_until(
            lambda: client.services_are_ready(), f'parameter services of {name}', {name: proc}
        )
        listed = client.list_parameters([], 0)
        got = client.get_parameters([parameter, 'use_sim_time'])
        probe.spin_until(lambda: listed.done() and got.done(), 'the answers', {name: proc})
        assert parameter in listed.result().result.names
        value, sim_time = got.result().values
        assert value.type == ParameterType.PARAMETER_STRING
        if expected is not None:
            assert value.string_value == expected
        assert sim_time.type == ParameterType.PARAMETER_BOOL
        assert proc.poll() is None, f'{name} exited while answering'
    finally:
        proc.terminate()
        try:
            proc.wait(DEADLINE_S)
        finally:
            reap(proc)
            probe.close()
