"""The launch file, with stand-ins for `launch` and `launch_ros` (not installable here): it
starts the nodes `vehicle-sim run` / `vehicle-sim live` start, with their parameters, the
scenario's own vehicle and its controllers hosted in the chassis."""

from __future__ import annotations

import importlib.util
import os
import shlex
import subprocess
import sys
import types
from pathlib import Path
from typing import Any

import docs_site
import pytest
import yaml

from vehicle_sim.errors import BagError, ParameterError, ScenarioError
from vehicle_sim.graph.process import LAUNCHER_PID_ENV
from vehicle_sim.launcher import processes
from vehicle_sim.launcher.environment import DOMAINS
from vehicle_sim.launcher.nodes import NodeSpec
from vehicle_sim.launcher.run import SyncControl, scenario_nodes
from vehicle_sim.scenario import load_scenario

LAUNCH_FILE = Path(__file__).resolve().parents[1] / 'launch' / 'vehicle_sim.launch.py'


class Action:
    """A launch action: what it was made with."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        self.args, self.kwargs = args, kwargs


class Configuration:
    """LaunchConfiguration: ``perform`` gives the launch argument's value."""

    values: dict[str, str] = {}

    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: object) -> str:
        return self.values[self.name]


@pytest.fixture
def launch_file(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> Any:
    """The launch file as a module, imported against stand-in launch packages; node logs (and
    the vehicle params files) go to ``tmp_path``."""
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros_log'))
    stub: Any = types.SimpleNamespace
    modules = {
        'launch': stub(LaunchContext=object, LaunchDescription=list),
        'launch.actions': stub(
            DeclareLaunchArgument=Action, EmitEvent=Action, LogInfo=Action,
            OpaqueFunction=Action, RegisterEventHandler=Action,
        ),
        'launch.event_handlers': stub(OnProcessExit=Action),
        'launch.events': stub(Shutdown=Action),
        'launch.substitutions': stub(LaunchConfiguration=Configuration),
        'launch_ros': stub(),
        'launch_ros.actions': stub(Node=Action),
    }  # fmt: skip
    for name, module in modules.items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location('vehicle_sim_launch', LAUNCH_FILE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def launched(
    launch_file: Any,
    monkeypatch: pytest.MonkeyPatch,
    configurations: dict[str, str] | None = None,
    **values: str,
) -> dict[str, Any]:
    """The nodes the launch starts for the arguments ``values`` (the rest at their defaults)
    and ros2 launch's own ``configurations`` (``launch-prefix``: ``--launch-prefix``), by
    name: ``{'executable', 'parameters', 'vehicle', 'vehicle_file', 'env', 'log', 'prefix',
    'exec_name'}`` (``vehicle``: the params file's values; ``env``: what it adds to the
    environment; ``log``: the launch's first message; ``prefix``: the command before the
    node's; ``exec_name``: launch's label of the process).
    Checks that the chassis exiting ends the launch."""
    description = launch_file.generate_launch_description()
    defaults = {a.args[0]: a.kwargs['default_value'] for a in description[:-1]}
    monkeypatch.setattr(Configuration, 'values', {**defaults, **values})
    (graph,) = [a for a in description if a.kwargs.get('function') is launch_file.graph]
    context = types.SimpleNamespace(launch_configurations=dict(configurations or {}))
    log, *nodes, handler = graph.kwargs['function'](context)
    found = {}
    for node in nodes:
        vehicle_file, parameters = node.kwargs['parameters']
        vehicle = yaml.safe_load(Path(vehicle_file).read_text())['/**']['ros__parameters']
        found[node.kwargs['name']] = {
            'executable': node.kwargs['executable'], 'parameters': parameters,
            'vehicle': vehicle, 'vehicle_file': vehicle_file, 'env': node.kwargs['additional_env'],
            'log': log.kwargs['msg'], 'prefix': node.kwargs.get('prefix'),
            'exec_name': node.kwargs.get('exec_name'),
        }  # fmt: skip
        assert node.kwargs['package'] == 'vehicle_sim'
    (event_handler,) = handler.args
    assert event_handler.kwargs['target_action'].kwargs['name'] == 'chassis'
    return found


def run_nodes(name: str, bag: Path | None, log_dir: Path) -> list[NodeSpec]:
    """The nodes `vehicle-sim run NAME` starts (its controllers hosted in the chassis)."""
    scenario = load_scenario(name)
    log_dir.mkdir()
    return scenario_nodes(
        scenario, scenario.load_vehicle(None), log_dir, rate=1.0, timeout=5.0, bag=bag,
        overwrite=False, recording=None, sync=SyncControl().with_scenario(scenario),
    )  # fmt: skip


@pytest.mark.parametrize('bag', [False, True])
@pytest.mark.parametrize(
    'name', ['iso3888_double_lane_change', 'ex4_step_steer_small', 'handling_v1_step_u40']
)
def test_a_scenario_launch_starts_the_nodes_of_vehicle_sim_run(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch, tmp_path: Path, name: str, bag: bool
) -> None:
    into = tmp_path / 'bag' if bag else None
    expected = run_nodes(name, into, tmp_path / 'run')
    args = {'scenario': name, 'bag': str(into) if into else ''}
    nodes = launched(launch_file, monkeypatch, **args)
    assert list(nodes) == [spec.name for spec in expected]
    for spec in expected:
        node = nodes[spec.name]
        vehicle = yaml.safe_load(Path(spec.parameters.pop('__params_file')).read_text())
        assert node['vehicle'] == vehicle['/**']['ros__parameters']
        assert node['executable'] == spec.executable
        if 'vehicle' in spec.parameters:  # the recorder stores the params file of the run
            spec.parameters['vehicle'] = node['vehicle_file']
        assert node['parameters'] == {**spec.parameters, 'run_id': node['parameters']['run_id']}
    assert len({node['parameters']['run_id'] for node in nodes.values()}) == 1


def test_a_closed_loop_scenario_hosts_its_controllers(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    nodes = launched(launch_file, monkeypatch, scenario='iso3888_double_lane_change')
    chassis = nodes['chassis']['parameters']
    scenario = load_scenario('iso3888_double_lane_change')
    assert chassis['controllers_scenario'] == str(Path(scenario.source).resolve())
    assert chassis['sync_controllers'] == ['path_follower', 'speed_controller']
    assert not {'path_follower', 'speed_controller'} & set(nodes)


def test_a_scenario_runs_its_own_vehicle_unless_told(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """handling_v1_step_u40 names handling_vehicle1 (m = 2000 kg), not the ex4 car."""
    own = launched(launch_file, monkeypatch, scenario='handling_v1_step_u40')
    assert own['front_tyre']['vehicle']['chassis']['mass'] == 2000.0
    told = launched(launch_file, monkeypatch, scenario='handling_v1_step_u40', vehicle='ex4_car')
    assert told['front_tyre']['vehicle']['chassis']['mass'] != 2000.0


@pytest.mark.parametrize('bag', [False, True])
def test_live_mode_runs_until_stopped(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch, tmp_path: Path, bag: bool
) -> None:
    into = str(tmp_path / 'live') if bag else ''
    nodes = launched(launch_file, monkeypatch, bag=into, initial_u='15', rate='0')
    assert set(nodes) == {'front_tyre', 'rear_tyre', 'chassis'} | ({'recorder'} if bag else set())
    chassis = nodes['chassis']['parameters']
    assert chassis['use_player'] is False
    assert (chassis['duration'], chassis['initial_u'], chassis['rate']) == (0.0, 15.0, 0.0)
    assert (chassis['recorder_window'] > 0) == bag


def test_bad_arguments_are_named(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    with pytest.raises(ScenarioError, match='no_such_scenario'):
        launched(launch_file, monkeypatch, scenario='no_such_scenario')
    (tmp_path / 'taken').mkdir()
    for scenario in ('ex4_step_steer_small', ''):
        with pytest.raises(BagError, match='bag directory exists'):
            launched(launch_file, monkeypatch, scenario=scenario, bag=str(tmp_path / 'taken'))


def test_the_interface_reference_renders_every_launch_argument(launch_file: Any) -> None:
    """The docs' table (read from the file without `launch`) is the file's ARGUMENTS as the
    launch sees them, each with its default and description."""
    assert 'launch-arguments' in docs_site.tables_on()
    shown = [
        (f'{name}:=', default or '""', text)
        for name, (default, text) in launch_file.ARGUMENTS.items()
    ]
    assert docs_site.rendered('launch-arguments') == shown


def test_each_launch_is_a_run_of_its_own(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Two launches in one domain must not take each other's messages (README: run_id)."""
    first, second = (launched(launch_file, monkeypatch)['chassis'] for _ in range(2))
    assert first['parameters']['run_id'] != second['parameters']['run_id']
    mine = launched(launch_file, monkeypatch, run_id='mine')
    assert {node['parameters']['run_id'] for node in mine.values()} == {'mine'}


def test_the_nodes_stay_on_this_machine_in_a_domain_of_their_own(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The network rule, as for `vehicle-sim run`: loopback discovery and a free domain unless
    the shell sets them; the graph's Fast DDS profile; the domain logged for the user."""
    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE')
    monkeypatch.delenv('ROS_DOMAIN_ID')
    monkeypatch.delenv('FASTRTPS_DEFAULT_PROFILES_FILE', raising=False)
    nodes = launched(launch_file, monkeypatch, scenario='ex4_step_steer_small')
    (env,) = {tuple(sorted(node['env'].items())) for node in nodes.values()}
    added = dict(env)
    assert added['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert int(added['ROS_DOMAIN_ID']) in DOMAINS
    assert Path(added['FASTRTPS_DEFAULT_PROFILES_FILE']).name == 'fastdds.xml'
    assert nodes['chassis']['log'] == (
        f'vehicle_sim: ROS_DOMAIN_ID={added["ROS_DOMAIN_ID"]} '
        'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST'
    )
    monkeypatch.setenv('ROS_DOMAIN_ID', '42')
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET')
    told = launched(launch_file, monkeypatch, scenario='ex4_step_steer_small')
    assert not {'ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE'} & set(told['chassis']['env'])
    assert 'ROS_DOMAIN_ID=42 ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET' in told['chassis']['log']


def test_an_invalid_domain_is_refused_before_any_file_is_made(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv('ROS_DOMAIN_ID', '234')
    monkeypatch.setenv('ROS_LOG_DIR', str(tmp_path / 'ros'))
    with pytest.raises(ParameterError, match="^ROS_DOMAIN_ID = '234': must be an integer 0..232"):
        launched(launch_file, monkeypatch, scenario='ex4_step_steer_small')
    assert not (tmp_path / 'ros').exists()


def run_start(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> dict[str, Any]:
    """How `vehicle-sim run` starts a node process: the keyword arguments of its Popen."""
    started: dict[str, Any] = {}

    def popen(argv: list[str], **kwargs: Any) -> Any:
        started.update(kwargs)
        return types.SimpleNamespace(poll=lambda: 0, returncode=0)  # exited at once

    with monkeypatch.context() as patch:
        patch.setattr(processes.subprocess, 'Popen', popen)
        with processes.Graph([NodeSpec('front_tyre', 'tyre')], {}, tmp_path) as graph:
            graph.start()
    return started


SESSION_PROBE = 'import os; print(os.getpid(), os.getsid(0))'


def test_each_node_runs_in_a_session_of_its_own_as_vehicle_sim_run_starts_it(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """`vehicle-sim run` starts each node in a session of its own, and tells it the launcher's
    pid (it stops when the launcher dies). Left in ros2 launch's session (the terminal's), the
    nodes were one CFS autogroup sharing one process's CPU time against every other session:
    the graph stepped 1.9-2.6 times slower on a busy machine (docs/BENCHMARKS.md). The launch's
    prefix, run as launch runs a node (a child of this process, in its process group), runs the
    command in place (the pid launch signals is the node's) in a session it leads."""
    reference = run_start(monkeypatch, tmp_path)
    assert reference['start_new_session'] is True
    assert reference['env'][LAUNCHER_PID_ENV] == str(os.getpid())
    nodes = launched(launch_file, monkeypatch, scenario='ex4_braking')
    assert {node['env'].get(LAUNCHER_PID_ENV) for node in nodes.values()} == {str(os.getpid())}
    assert all(node['exec_name'] == node['executable'] for node in nodes.values())  # not setsid
    for prefix in {node['prefix'] for node in nodes.values()}:
        assert prefix is not None, 'no prefix: the node stays in the session of ros2 launch'
        argv = [*shlex.split(prefix), sys.executable, '-c', SESSION_PROBE]
        child = subprocess.Popen(argv, stdout=subprocess.PIPE, text=True)
        out, _ = child.communicate(timeout=30)
        assert child.returncode == 0
        assert out.split() == [str(child.pid)] * 2  # its own pid; the session it leads


@pytest.mark.parametrize('only', ['', 'chassis'])
def test_a_users_launch_prefix_is_applied_as_launch_applies_it(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch, only: str
) -> None:
    """``ros2 launch --launch-prefix 'gdb -ex run --args' [--launch-prefix-filter RE]``: the
    nodes the filter matches are left to launch (no prefix of the file's: launch applies the
    user's; no launcher pid: gdb is the node's parent), the others keep their own session."""
    told = {'launch-prefix': 'gdb -ex run --args', 'launch-prefix-filter': only}
    nodes = launched(launch_file, monkeypatch, told, scenario='ex4_braking')
    for name, node in nodes.items():
        users = not only or name == 'chassis'
        assert (node['prefix'] is None) == users
        assert (LAUNCHER_PID_ENV in node['env']) != users
