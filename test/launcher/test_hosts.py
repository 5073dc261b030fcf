"""The graph split over hosts (``vehicle_sim/launcher/hosts.py``): which nodes a side starts,
the run description both sides compare and the refusals naming a difference (no DDS here)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from vehicle_sim.errors import ParameterError, ScenarioError
from vehicle_sim.launcher import hosts
from vehicle_sim.launcher.environment import ros_environment
from vehicle_sim.launcher.hosts import (
    Split,
    check_run_id,
    describe,
    graph_names,
    new_run_id,
    refuse_mismatch,
    removed_on_refusal,
    require_domain,
    select_nodes,
)
from vehicle_sim.launcher.nodes import NODE_MODULES, NodeSpec, command_line
from vehicle_sim.launcher.run import SyncControl, scenario_nodes
from vehicle_sim.params import load_vehicle
from vehicle_sim.scenario import Scenario, load_scenario

STEP = 'ex4_step_steer_small'
DLC = 'iso3888_double_lane_change'  # lists the controllers path_follower, speed_controller


def _graph(
    tmp_path: Path, scenario: Scenario, *, bag: bool = True, **options: bool
) -> list[NodeSpec]:
    return scenario_nodes(
        scenario, scenario.load_vehicle(), tmp_path, rate=0.0, timeout=5.0,
        bag=tmp_path / 'bag' if bag else None, overwrite=False, recording=None,
        sync=SyncControl().with_scenario(scenario), **options,
    )  # fmt: skip


def test_a_side_starts_only_its_nodes_in_the_graph_s_order(tmp_path: Path) -> None:
    nodes = _graph(tmp_path, load_scenario(STEP))
    picked = select_nodes(nodes, Split(('rear_tyre', 'front_tyre'), 'r1'), recorded=True)
    assert [n.name for n in picked] == ['front_tyre', 'rear_tyre']
    assert [n.name for n in nodes if n not in picked] == ['recorder', 'player', 'chassis']
    assert all(n.parameters['run_id'] == 'r1' for n in _graph(tmp_path, load_scenario(STEP),
               run_id='r1'))  # fmt: skip


def test_a_hosted_recorder_is_named_recorder_and_comes_with_the_chassis(tmp_path: Path) -> None:
    nodes = _graph(tmp_path, load_scenario(STEP), hosted_recorder=True)
    assert 'recorder' not in [n.name for n in nodes]
    assert sorted(graph_names(nodes, recorded=True)) == sorted(
        ['chassis', 'front_tyre', 'rear_tyre', 'player', 'recorder']
    )
    (chassis,) = select_nodes(nodes, Split(('chassis', 'recorder'), 'r'), recorded=True)
    assert chassis.executable == 'chassis_recording'


def test_an_unknown_node_is_refused_naming_it_and_the_graph_s_nodes(tmp_path: Path) -> None:
    nodes = _graph(tmp_path, load_scenario(STEP))
    with pytest.raises(ScenarioError) as err:
        select_nodes(nodes, Split(('chassis', 'lateral'), 'r'), recorded=True)
    assert "'lateral' is not a node of this run's graph" in str(err.value)
    assert 'recorder, front_tyre, rear_tyre, player, chassis' in str(err.value)


def test_the_recorder_of_a_run_without_a_bag_is_refused(tmp_path: Path) -> None:
    nodes = _graph(tmp_path, load_scenario(STEP), bag=False)
    with pytest.raises(ScenarioError, match=r"'recorder' .*\(--no-bag: no recorder\)"):
        select_nodes(nodes, Split(('recorder',), 'r'), recorded=False)


def test_a_hosted_controller_must_run_as_a_process_to_be_named(tmp_path: Path) -> None:
    scenario = load_scenario(DLC)
    hosted = [c.name for c in scenario.controllers]
    with pytest.raises(ScenarioError, match='add --controller-processes'):
        select_nodes(_graph(tmp_path, scenario), Split(('path_follower',), 'r'),
                     recorded=True, hosted_controllers=hosted)  # fmt: skip
    nodes = _graph(tmp_path, scenario, controller_processes=True)
    (picked,) = select_nodes(nodes, Split(('path_follower',), 'r'), recorded=True)
    assert picked.executable == 'controller'


def _described(tmp_path: Path, scenario: Scenario, **vehicle: object) -> dict[str, object]:
    nodes = _graph(tmp_path, scenario)
    car = load_vehicle(scenario.vehicle or 'ex4_car', vehicle or None)
    return describe('r', scenario, car, graph_names(nodes, recorded=True))


def test_the_same_command_on_both_sides_agrees(tmp_path: Path) -> None:
    scenario = load_scenario(STEP)
    refuse_mismatch(_described(tmp_path, scenario), _described(tmp_path, scenario))


def test_another_scenario_is_refused_naming_both(tmp_path: Path) -> None:
    here, there = load_scenario(STEP), load_scenario('ex4_braking')
    with pytest.raises(ScenarioError) as err:
        refuse_mismatch(_described(tmp_path, here), _described(tmp_path, there))
    assert "scenario 'ex4_step_steer_small', the chassis' side 'ex4_braking'" in str(err.value)


def test_an_edited_copy_of_the_scenario_is_refused_naming_the_key(tmp_path: Path) -> None:
    shipped = load_scenario(STEP)
    data = yaml.safe_load(Path(shipped.source).read_text())
    data['events'][0]['value'] = 0.03
    copy = tmp_path / f'{STEP}.yaml'
    copy.write_text(yaml.safe_dump(data))
    with pytest.raises(ScenarioError, match=r"scenario 'ex4_step_steer_small': its 'events'"):
        refuse_mismatch(_described(tmp_path, load_scenario(copy)), _described(tmp_path, shipped))
    data['events'][0]['value'] = 0.02  # the same content, written otherwise: agrees
    copy.write_text('# a comment\n' + yaml.safe_dump(data, default_flow_style=True))
    refuse_mismatch(_described(tmp_path, load_scenario(copy)), _described(tmp_path, shipped))


def test_another_vehicle_is_refused_naming_the_parameter_and_both_values(
    tmp_path: Path,
) -> None:
    scenario = load_scenario(STEP)
    mass = load_vehicle('ex4_car').chassis.mass
    here = _described(tmp_path, scenario, **{'chassis.mass': mass + 100.0})
    with pytest.raises(ParameterError) as err:
        refuse_mismatch(here, _described(tmp_path, scenario))
    assert f"vehicle chassis.mass = {mass + 100.0!r} on this side, {mass!r} on the chassis'" in (
        str(err.value)
    )


def test_a_graph_without_the_recorder_is_refused_naming_it(tmp_path: Path) -> None:
    scenario = load_scenario(STEP)
    car = scenario.load_vehicle()
    here = describe('r', scenario, car, graph_names(_graph(tmp_path, scenario), recorded=True))
    no_bag = _graph(tmp_path, scenario, bag=False)
    there = describe('r', scenario, car, graph_names(no_bag, recorded=False))
    with pytest.raises(ScenarioError, match=r"only this side's has \['recorder'\]"):
        refuse_mismatch(here, there)


def test_the_description_reads_back_as_it_was_written(tmp_path: Path) -> None:
    scenario = load_scenario(STEP)
    described = _described(tmp_path, scenario)
    node = hosts.announcer(described, tmp_path)
    assert yaml.safe_load(Path(node.parameters['description']).read_text()) == described
    assert command_line(node)[2] == NODE_MODULES[hosts.ANNOUNCER_EXECUTABLE]
    assert 'run_description' not in graph_names([node], recorded=False)


def test_a_split_needs_its_domain_given() -> None:
    with pytest.raises(ParameterError, match='ROS_DOMAIN_ID is not set'):
        require_domain({})
    assert require_domain({'ROS_DOMAIN_ID': '42'}) == 42


@pytest.mark.parametrize('bad', ['', 'a b', 'x' * 65, 'semi;colon'])
def test_a_bad_run_id_is_refused_naming_the_rule(bad: str) -> None:
    with pytest.raises(ParameterError) as err:
        check_run_id(bad)
    assert f'--run-id {bad!r}: must be' in str(err.value)


def test_a_fresh_run_id_is_one_the_nodes_take() -> None:
    run_id = new_run_id()
    assert check_run_id(run_id) == run_id


def test_network_discovery_is_opt_in_and_static_peers_pass_through() -> None:
    base = {'ROS_DOMAIN_ID': '7', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}
    assert ros_environment(base=base)['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert ros_environment(base={'ROS_DOMAIN_ID': '7'})['ROS_AUTOMATIC_DISCOVERY_RANGE'] == (
        'LOCALHOST'
    )
    assert ros_environment(network=True, base=base)['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
    peers = ros_environment(base={**base, 'ROS_STATIC_PEERS': '192.0.2.2;192.0.2.3'})
    assert peers['ROS_STATIC_PEERS'] == '192.0.2.2;192.0.2.3'
    assert peers['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def test_a_refused_split_leaves_no_bag_it_made(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    (bag / 'log').mkdir(parents=True)
    with pytest.raises(ScenarioError), removed_on_refusal(bag):
        raise ScenarioError('refused')
    assert not bag.exists()
    kept = tmp_path / 'kept'
    kept.mkdir()
    with pytest.raises(ScenarioError), removed_on_refusal(None):
        raise ScenarioError('refused')
    assert kept.exists()
