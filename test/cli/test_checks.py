"""Option checks made before a command starts anything (``vehicle_sim/cli/checks.py``): a bad
value is argparse's usage error naming the option, the value and the allowed range, exit 2,
and nothing is started or written."""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

import pytest

from vehicle_sim.cli.checks import output_path
from vehicle_sim.cli.main import SUBCOMMANDS, build_parser, main
from vehicle_sim.launcher import sessions
from vehicle_sim.ros_names import GRAPH_NODE_NAMES, MAX_NODE_NAME_LENGTH, NODE_NAME_RULE


@pytest.fixture(autouse=True)
def nothing_starts(monkeypatch: pytest.MonkeyPatch) -> None:
    """A command that gets past its options is a test failure: no graph, run or report starts
    (and these tests start no DDS)."""

    def started(*_args: object, **_kwargs: object) -> None:
        pytest.fail('the command started its work')

    for module_name, _ in SUBCOMMANDS.values():
        monkeypatch.setattr(importlib.import_module(module_name), 'main', started)
    monkeypatch.setattr(sessions, 'run_scenario', started)  # what run and live call
    monkeypatch.setattr(sessions, 'run_live', started)


# command, option, value, what the message names as allowed
BAD_OPTIONS = [
    ('run', '--rate', '-1', 'a finite number >= 0'),
    ('run', '--rate', 'nan', 'a finite number >= 0'),
    ('run', '--rate', 'inf', 'a finite number >= 0'),
    ('run', '--timeout', '0', 'a finite number in (0, 1e+06] s'),
    ('run', '--timeout', '-5', 'a finite number in (0, 1e+06] s'),
    ('run', '--timeout', 'nan', 'a finite number in (0, 1e+06] s'),
    ('run', '--max-bag-duration', '-1', 'a finite number in [0, 1e+09] s of sim time'),
    ('run', '--topic-regex', '(', 'not a valid regular expression'),
    ('run', '--exclude-regex', '[', 'not a valid regular expression'),
    ('run', '--sync-controller', 'bad name!', f'a ROS node name ({NODE_NAME_RULE}'),
    ('run', '--sync-controller', 'ñandú', 'a ROS node name'),
    ('run', '--sync-controller', 'x' * (MAX_NODE_NAME_LENGTH + 1), 'a ROS node name'),
    # A graph node's own name: the chassis waited the 60 s start-up timeout for itself.
    *(
        ('run', '--sync-controller', name, 'is a node of the graph itself')
        for name in GRAPH_NODE_NAMES
    ),
    ('run', '--control-period', '0', 'an integer in [1, 1000] steps'),
    ('run', '--control-period', '1001', 'an integer in [1, 1000] steps'),
    ('run', '--control-period', '2.5', 'an integer in [1, 1000] steps'),
    ('run', '--control-delay', '5000', 'an integer in [1, 1000] steps'),
    ('run', '--control-delay', '0', 'an integer in [1, 1000] steps'),
    ('live', '--duration', '-1', 'a finite number in [0, 1e+09] s'),
    ('live', '--duration', 'nan', 'a finite number in [0, 1e+09] s'),
    ('live', '--rate', '-2', 'a finite number >= 0'),
    ('live', '--speed', 'nan', 'a finite number in [-150, 150] m/s'),
    ('live', '--speed', '1e9', 'a finite number in [-150, 150] m/s'),
    ('live', '--timeout', '0', 'a finite number in (0, 1e+06] s'),
    # Finite but past int64 nanoseconds: an OverflowError traceback in the chassis or recorder.
    ('run', '--timeout', '1e308', 'a finite number in (0, 1e+06] s'),
    ('live', '--duration', '1e308', 'a finite number in [0, 1e+09] s'),
    ('run', '--max-bag-duration', '1e308', 'a finite number in [0, 1e+09] s of sim time'),
    # Past a ROS integer parameter (int64): the recorder refused it once the graph was up.
    ('run', '--max-bag-size', str(2**63), 'an integer in [1048576, 9223372036854775807] bytes'),
    # An empty --vehicle was 'not given': the scenario's own vehicle, without a word.
    ('run', '--vehicle', '', 'must name a vehicle preset or params file'),
    ('live', '--vehicle', ' ', 'must name a vehicle preset or params file'),
    ('drive', '--speed', 'nan', 'a finite number in [-150, 150] m/s'),  # live's options
]


def argv(command: str, *options: str) -> list[str]:
    """``command`` (``run`` with a scenario) and its options."""
    return [command, *(['ex4_braking'] if command == 'run' else []), *options]


@pytest.mark.parametrize(('command', 'option', 'value', 'allowed'), BAD_OPTIONS)
def test_a_bad_value_is_refused_before_anything_starts(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    command: str,
    option: str,
    value: str,
    allowed: str,
) -> None:
    bag = tmp_path / 'bag'
    with pytest.raises(SystemExit) as stop:
        main(argv(command, '--bag', str(bag), option, value))
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert f'argument {option}: {value!r}' in err, err
    assert allowed in err, err
    assert 'Traceback' not in err
    assert not bag.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ('command', 'option', 'value', 'parsed'),
    [
        ('run', '--rate', '2.5', 2.5),
        ('run', '--timeout', '0.5', 0.5),
        ('run', '--max-bag-duration', '0', 0.0),
        ('run', '--topic-regex', '^/vehicle/odometry$', '^/vehicle/odometry$'),
        ('run', '--sync-controller', 'my_controller_2', ['my_controller_2']),
        ('run', '--control-period', '1000', 1000),
        ('run', '--control-delay', '1', 1),
        ('live', '--speed', '-150', -150.0),
        ('live', '--duration', '0', 0.0),
    ],
)
def test_a_good_value_is_passed_on(command: str, option: str, value: str, parsed: object) -> None:
    args = build_parser().parse_args(argv(command, option, value))
    assert getattr(args, option.lstrip('-').replace('-', '_')) == parsed


def test_no_bag_and_a_bag_directory_are_refused_together(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    with pytest.raises(SystemExit) as stop:
        main(argv('run', '--no-bag', '--bag', str(tmp_path / 'bag')))
    assert stop.value.code == 2
    assert 'argument --bag: not allowed with argument --no-bag' in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# Every option that names a file or folder to write: (command, option).
OUTPUT_OPTIONS = [
    (['run', 'ex4_braking'], '--bag'),
    (['live'], '--bag'),
    (['drive'], '--bag'),
    (['simulate', 'ex4_braking'], '--csv'),
    (['analyse', 'bag'], '--out'),
    (['analyse', 'bag'], '--csv'),
    (['compare', 'a', 'b'], '--out'),
    (['report'], '--out'),
    (['dlc-sweep'], '--csv'),
    (['sweep', 'spec.yaml'], '--out'),
    (['sine-dwell'], '--csv'),
    (['fit-tyre'], '--plot'),
    (['replay', 'bag'], '--bag'),
    (['replay', 'bag'], '--csv'),
    (['replay', 'bag'], '--scenario'),
]
INPUT_OPTIONS = {('fit-tyre', 'csv'), ('dlc-sweep', 'scenario')}  # options naming a file to read


@pytest.mark.parametrize(('command', 'option'), OUTPUT_OPTIONS, ids=lambda v: str(v))
@pytest.mark.parametrize('char', ['\n', '\r', '\t', '\x1b', '\x00', '\x7f', '\x85'])
def test_a_control_character_in_an_output_path_is_refused(
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
    tmp_path: Path,
    command: list[str],
    option: str,
    char: str,
) -> None:
    monkeypatch.chdir(tmp_path)
    path = f'out{char}put'
    with pytest.raises(SystemExit) as stop:
        main([*command, option, path])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert f'argument {option}: {path!r}: control character {char!r} at position 3' in err, err
    assert list(tmp_path.iterdir()) == []


def test_every_output_option_takes_the_output_path_check() -> None:
    """An option named bag, csv, out, plot or scenario (a place to write) is checked by
    output_path."""
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    seen = set()
    for name, parser in sub.choices.items():
        for action in parser._actions:
            if action.dest in ('bag', 'csv', 'out', 'plot', 'scenario') and action.option_strings:
                if (name, action.dest) not in INPUT_OPTIONS:
                    assert action.type is output_path, (name, action.option_strings)
                    seen.add((name, action.option_strings[0]))
    assert seen == {(c[0], o) for c, o in OUTPUT_OPTIONS}


@pytest.mark.parametrize('command', [['simulate', 'ex4_braking'], ['dlc-sweep']])
def test_an_empty_vehicle_is_refused(
    capsys: pytest.CaptureFixture[str], command: list[str]
) -> None:
    with pytest.raises(SystemExit) as stop:
        build_parser().parse_args([*command, '--vehicle', ''])
    assert stop.value.code == 2
    assert "argument --vehicle: '': must name a vehicle preset" in capsys.readouterr().err


@pytest.mark.parametrize('command', ['report', 'dlc-sweep'])
def test_the_cluster_options_are_one_or_the_other(
    command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    parser = build_parser()
    args = parser.parse_args([command, '--scheduler', 'tcp://127.0.0.1:8786'])
    assert (args.jobs, args.scheduler) == (None, 'tcp://127.0.0.1:8786')
    assert parser.parse_args([command, '--jobs', '3']).jobs == 3
    with pytest.raises(SystemExit) as exit_info:
        parser.parse_args([command, '--jobs', '2', '--scheduler', 'tcp://127.0.0.1:8786'])
    assert exit_info.value.code == 2
    assert 'not allowed with argument --jobs' in capsys.readouterr().err
