"""Option checks made before a command starts anything (``vehicle_sim/cli/checks.py``): a bad
value is argparse's usage error naming the option, the value and the allowed range, exit 2,
and nothing is started or written."""

from __future__ import annotations

from pathlib import Path

import pytest

from vehicle_sim.cli import live as cli_live
from vehicle_sim.cli import run as cli_run
from vehicle_sim.cli.main import build_parser, main


@pytest.fixture(autouse=True)
def nothing_starts(monkeypatch: pytest.MonkeyPatch) -> None:
    """A graph start is a test failure (and these tests start no DDS)."""

    def started(*_args: object, **_kwargs: object) -> None:
        pytest.fail('the graph was started')

    monkeypatch.setattr(cli_run, 'run_scenario', started)
    monkeypatch.setattr(cli_live, 'run_live', started)


# command, option, value, what the message names as allowed
BAD_OPTIONS = [
    ('run', '--rate', '-1', 'a finite number >= 0'),
    ('run', '--rate', 'nan', 'a finite number >= 0'),
    ('run', '--rate', 'inf', 'a finite number >= 0'),
    ('run', '--timeout', '0', 'a finite number > 0 s'),
    ('run', '--timeout', '-5', 'a finite number > 0 s'),
    ('run', '--timeout', 'nan', 'a finite number > 0 s'),
    ('run', '--max-bag-duration', '-1', 'a finite number >= 0 s of sim time'),
    ('run', '--topic-regex', '(', 'not a valid regular expression'),
    ('run', '--exclude-regex', '[', 'not a valid regular expression'),
    ('run', '--sync-controller', 'bad name!', 'a ROS node name (1 to 255 ASCII letters'),
    ('run', '--sync-controller', 'ñandú', 'a ROS node name'),
    ('run', '--sync-controller', 'x' * 256, 'a ROS node name'),
    ('run', '--control-period', '0', 'an integer in [1, 1000] steps'),
    ('run', '--control-period', '1001', 'an integer in [1, 1000] steps'),
    ('run', '--control-period', '2.5', 'an integer in [1, 1000] steps'),
    ('run', '--control-delay', '5000', 'an integer in [1, 1000] steps'),
    ('run', '--control-delay', '0', 'an integer in [1, 1000] steps'),
    ('live', '--duration', '-1', 'a finite number >= 0 s'),
    ('live', '--duration', 'nan', 'a finite number >= 0 s'),
    ('live', '--rate', '-2', 'a finite number >= 0'),
    ('live', '--speed', 'nan', 'a finite number in [-150, 150] m/s'),
    ('live', '--speed', '1e9', 'a finite number in [-150, 150] m/s'),
    ('live', '--timeout', '0', 'a finite number > 0 s'),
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
