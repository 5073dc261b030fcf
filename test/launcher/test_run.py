"""Problems after a finished run: a tyre's are reported, the recorder's are an error; the
nodes and chassis parameters of a scenario with controllers."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from vehicle_sim.errors import LaunchError, ScenarioError, VehicleSimError
from vehicle_sim.launcher import Graph, command_line, environment, run
from vehicle_sim.launcher.run import GraphRun, SyncControl, scenario_nodes, teardown_problems
from vehicle_sim.params import load_vehicle
from vehicle_sim.scenario import Scenario, load_scenario

RUN = {'rate': 0.0, 'timeout': 5.0, 'bag': None, 'overwrite': False, 'recording': None}


def test_a_tyre_failing_after_the_run_is_reported_not_raised(tmp_path: Path) -> None:
    (tmp_path / 'player.stderr').write_text('Traceback: something at exit\n')
    problems = teardown_problems(
        Graph([], {}, tmp_path), {'chassis': 0, 'front_tyre': 0, 'player': 1}
    )
    assert len(problems) == 1
    assert "node 'player' exited with code 1" in problems[0]
    assert 'something at exit' in problems[0] and 'after the run was complete' in problems[0]


def test_the_recorder_failing_after_the_run_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(VehicleSimError, match="node 'recorder' exited with code 1"):
        teardown_problems(Graph([], {}, tmp_path), {'chassis': 0, 'recorder': 1})


def test_clean_exits_report_nothing(tmp_path: Path) -> None:
    codes = {'chassis': 0, 'front_tyre': 0, 'rear_tyre': 0, 'player': 0, 'recorder': 0}
    assert teardown_problems(Graph([], {}, tmp_path), codes) == ()


# -- a scenario's controllers: the node list, the chassis' parameters ---------------------------


@pytest.fixture
def dlc() -> Scenario:
    return load_scenario('iso3888_double_lane_change')


def test_a_scenario_s_controller_processes_arescenario_nodes_the_chassis_waits_for(
    dlc: Scenario, tmp_path: Path
) -> None:
    """One node per controller, named like its entry and given the scenario file (and the
    vehicle's params file, as every node); the chassis waits for them in their listed order,
    then for the external ones, with the scenario's period and delay."""
    sync = SyncControl(('mine',)).with_scenario(dlc)
    assert sync == SyncControl(('path_follower', 'speed_controller', 'mine'), 10, 10)
    vehicle = load_vehicle('ex4_car')
    nodes = {
        n.name: n
        for n in scenario_nodes(
            dlc, vehicle, tmp_path, **RUN, sync=sync, controller_processes=True
        )
    }
    scenario_file = str(Path(dlc.source).resolve())
    for name in ('path_follower', 'speed_controller'):
        node = nodes[name]
        assert node.executable == 'controller'
        assert node.parameters['scenario'] == scenario_file
        assert node.parameters['__params_file'] == str(tmp_path / 'vehicle.yaml')
        assert node.parameters['run_id'] == nodes['chassis'].parameters['run_id']
        assert node.parameters['use_sim_time'] is False  # reads no clock: no /clock reader
        argv = command_line(node)
        assert argv[1:3] == ['-m', 'vehicle_sim.nodes.controller']
        assert argv[argv.index('-r') + 1] == f'__node:={name}'
    chassis = nodes['chassis'].parameters
    assert chassis['sync_controllers'] == ['path_follower', 'speed_controller', 'mine']
    assert (chassis['control_period'], chassis['control_delay']) == (10, 10)
    assert 'controllers_scenario' not in chassis


def test_by_default_the_chassis_hosts_the_scenario_s_controllers(
    dlc: Scenario, tmp_path: Path
) -> None:
    """No controller process: the chassis gets the scenario file to host its controllers from,
    and still waits for them (and the external ones) by name."""
    sync = SyncControl(('mine',)).with_scenario(dlc)
    nodes = scenario_nodes(dlc, load_vehicle('ex4_car'), tmp_path, **RUN, sync=sync)
    assert [n.executable for n in nodes] == ['tyre', 'tyre', 'player', 'chassis']
    chassis = nodes[-1].parameters
    assert chassis['controllers_scenario'] == str(Path(dlc.source).resolve())
    assert chassis['sync_controllers'] == ['path_follower', 'speed_controller', 'mine']


def test_an_open_loop_scenario_starts_no_controller(tmp_path: Path) -> None:
    scenario = load_scenario('ex4_braking')
    assert SyncControl().with_scenario(scenario) == SyncControl()
    nodes = scenario_nodes(scenario, load_vehicle('ex4_car'), tmp_path, **RUN, sync=SyncControl())
    assert [n.executable for n in nodes] == ['tyre', 'tyre', 'player', 'chassis']
    assert 'sync_controllers' not in nodes[-1].parameters


@pytest.mark.parametrize(
    ('sync', 'error'),
    [
        (SyncControl((), 5), r'control_period = 10 .* control period of 5 steps; leave '
         r'--control-period out'),
        (SyncControl((), None, 3), r'control_delay = 10 .* control delay of 3 steps'),
        (SyncControl(('speed_controller',)), r"'speed_controller' is started with the graph"),
    ],
)  # fmt: skip
def test_options_contradicting_the_scenario_s_controllers_are_refused(
    dlc: Scenario, sync: SyncControl, error: str
) -> None:
    with pytest.raises(ScenarioError, match=error):
        sync.with_scenario(dlc)


@pytest.mark.parametrize(
    'sync', [SyncControl((), 10), SyncControl((), 10, 0), SyncControl((), None, 10)]
)
def test_options_equal_to_the_scenario_s_are_taken(dlc: Scenario, sync: SyncControl) -> None:
    assert sync.with_scenario(dlc).parameters()['control_period'] == 10


# -- where the recorder runs --------------------------------------------------------------------


@pytest.mark.parametrize(
    ('place', 'module'),
    [('process', ''), ('hosted', 'vehicle_sim.recorder.hosted'),
     ('piped', 'vehicle_sim.recorder.piped')],
)  # fmt: skip
def test_the_recorder_is_a_process_or_hosted_by_the_chassis(
    tmp_path: Path, place: str, module: str
) -> None:
    """Hosted or piped: no recorder process of the launcher's; the chassis runs the hosting
    (or the piping) module and gets, in a YAML file, the parameters a recorder process would get
    on its command line (with the run id; without sim time, whose /clock reader would cost the
    chassis a delivery per step)."""
    hosted = place != 'process'
    scenario = load_scenario('ex4_braking')
    run = {**RUN, 'bag': tmp_path / 'bag', 'recording': {'compression': 'lz4'}}
    nodes = {
        n.name: n
        for n in scenario_nodes(
            scenario, load_vehicle('ex4_car'), tmp_path, **run, sync=SyncControl(),
            hosted_recorder=place == 'hosted', piped_recorder=place == 'piped',
        )
    }  # fmt: skip
    chassis = nodes['chassis']
    assert chassis.parameters['recorder_window'] > 0
    if not hosted:
        assert chassis.executable == 'chassis' and 'recorder_params' not in chassis.parameters
        assert nodes['recorder'].parameters['compression'] == 'lz4'
        return
    assert 'recorder' not in nodes
    assert chassis.executable == {'hosted': 'chassis_recording', 'piped': 'chassis_piped'}[place]
    assert command_line(chassis)[2] == module
    params = yaml.safe_load(Path(chassis.parameters['recorder_params']).read_text())
    assert params['output'] == str((tmp_path / 'bag').resolve())
    assert (params['compression'], params['run_id']) == ('lz4', chassis.parameters['run_id'])
    assert params['expect_per_step_topics'] is True and params['commands_from_chassis'] is True
    assert params['use_sim_time'] is False


def _fail(*_: Any, **__: Any) -> None:
    raise LaunchError("node 'chassis' exited with code 1")


@pytest.mark.usefixtures('picks_domain')
@pytest.mark.parametrize('ends', ['done', 'failed', 'refused before the start'])
def test_a_run_gives_back_the_domain_it_reserved(
    monkeypatch: pytest.MonkeyPatch, ends: str
) -> None:
    """The graph's start faked: held while the nodes would run, given back however it ends
    (a pytest process, a report's cases, runs many in one process)."""
    before, during = dict(environment._held), []

    def play(nodes: Any, env: dict[str, str], *args: Any, **kwargs: Any) -> GraphRun:
        during.append(int(env['ROS_DOMAIN_ID']) in environment._held)
        if ends == 'failed':
            _fail()
        return GraphRun(1.0, 2.0, 1.5, 1000)

    monkeypatch.setattr(run, '_play', play)
    if ends == 'done':
        assert run.run_graph('ex4_braking').sim_s == 1.0
    else:
        with pytest.raises(LaunchError):
            run.run_graph('ex4_braking', on_start=_fail if ends != 'failed' else None)
    assert during == ([] if ends == 'refused before the start' else [True])
    assert environment._held == before
