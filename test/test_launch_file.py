"""The launch file's chassis, with stand-ins for `launch` and `launch_ros` (not installable
here): the parameters `vehicle-sim run` gives it, a closed-loop scenario's controllers hosted."""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path
from typing import Any

import pytest

from vehicle_sim.launcher.run import RECORDER_WINDOW, SyncControl, _nodes
from vehicle_sim.scenario import load_scenario

LAUNCH_FILE = Path(__file__).resolve().parents[1] / 'launch' / 'vehicle_sim.launch.py'


class Action:
    """A launch action or substitution: what it was made with."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        self.args, self.kwargs = args, kwargs


class Configuration:
    """LaunchConfiguration: ``perform`` gives the launch argument's value."""

    values: dict[str, str] = {}

    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: object) -> str:
        return self.values.get(self.name, '')


@pytest.fixture
def launch_file(monkeypatch: pytest.MonkeyPatch) -> Any:
    """The launch file as a module, imported against stand-in launch packages."""
    stub: Any = types.SimpleNamespace
    modules = {
        'ament_index_python': stub(),
        'ament_index_python.packages': stub(get_package_share_directory=lambda name: '/'),
        'launch': stub(LaunchContext=object, LaunchDescription=list),
        'launch.actions': stub(
            DeclareLaunchArgument=Action, EmitEvent=Action, OpaqueFunction=Action,
            RegisterEventHandler=Action,
        ),
        'launch.conditions': stub(IfCondition=Action),
        'launch.event_handlers': stub(OnProcessExit=Action),
        'launch.events': stub(Shutdown=Action),
        'launch.substitutions': stub(LaunchConfiguration=Configuration, PythonExpression=Action),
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


def chassis_of(launch_file: Any, monkeypatch: pytest.MonkeyPatch, **values: str) -> Any:
    """The chassis the launch file starts for launch arguments ``values``; checks that its
    exit ends the launch."""
    arguments = {'rate': '0.0', 'bag': '', 'initial_u': '20.0', **values}
    monkeypatch.setattr(Configuration, 'values', arguments)
    node, handler = launch_file.chassis(object())
    assert node.kwargs['executable'] == 'chassis'
    assert handler.args[0].kwargs['target_action'] is node
    vehicle, common, params = node.kwargs['parameters']
    assert vehicle.name == 'vehicle'
    assert common['use_sim_time'] is True
    return params


@pytest.mark.parametrize('bag', ['', 'out'])
@pytest.mark.parametrize('name', ['iso3888_double_lane_change', 'ex4_step_steer_small'])
def test_a_scenario_chassis_is_the_one_vehicle_sim_run_starts(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch, tmp_path: Path, name: str, bag: str
) -> None:
    scenario = load_scenario(name)
    sync = SyncControl().with_scenario(scenario)
    nodes = _nodes(
        scenario, scenario.load_vehicle(None), tmp_path, rate=0.0, timeout=5.0,
        bag=tmp_path / 'bag' if bag else None, overwrite=False, recording=None, sync=sync,
    )  # fmt: skip
    (run,) = [node.parameters for node in nodes if node.name == 'chassis']
    for launcher_only in ('timeout', 'report_progress', 'run_id', 'use_sim_time', '__params_file'):
        del run[launcher_only]
    params = chassis_of(launch_file, monkeypatch, scenario=name, bag=bag)
    assert params == run
    assert params['duration'] == scenario.duration


def test_a_closed_loop_scenario_hosts_its_controllers(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    params = chassis_of(launch_file, monkeypatch, scenario='iso3888_double_lane_change')
    scenario = load_scenario('iso3888_double_lane_change')
    assert params['controllers_scenario'] == str(Path(scenario.source).resolve())
    assert params['sync_controllers'] == ['path_follower', 'speed_controller']
    assert params['control_period'] == scenario.control.period


def test_live_mode_chassis_runs_until_stopped(
    launch_file: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    params = chassis_of(launch_file, monkeypatch, scenario='', bag='out', initial_u='15')
    assert params == {
        'use_player': False, 'duration': 0.0, 'rate': 0.0, 'initial_u': 15.0,
        'recorder_window': RECORDER_WINDOW,
    }  # fmt: skip


def test_the_description_declares_the_chassis_arguments(launch_file: Any) -> None:
    actions = launch_file.generate_launch_description()
    declared = {a.args[0] for a in actions if a.kwargs.get('description')}
    assert {'scenario', 'rate', 'bag', 'initial_u', 'vehicle', 'run_id'} <= declared
    (chassis,) = [a for a in actions if a.kwargs.get('function') is launch_file.chassis]
