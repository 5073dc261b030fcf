"""What ``vehicle-sim`` imports before a command's work starts (``vehicle_sim/cli/``): building
the parser, ``--help`` of every command, a refused option and ``scenarios`` import none of the
science stack, ROS or the bag libraries; each command imports its work when it runs.

Deterministic, not timed (the times are ``benchmarks/bench_startup.py``'s): each case runs in a
fresh interpreter, as ``python -m vehicle_sim.cli.main ARGS``, and reads the modules loaded when
it exits."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from vehicle_sim.cli.main import SUBCOMMANDS

# Runs the CLI module as `-m` does and writes sys.modules at exit, whatever the exit (argparse's
# SystemExit included), to the file named by the first argument.
WRAPPER = """
import json, runpy, sys
out, sys.argv = sys.argv[1], ['vehicle-sim', *sys.argv[2:]]
try:
    runpy.run_module('vehicle_sim.cli.main', run_name='__main__', alter_sys=True)
finally:
    with open(out, 'w') as f:
        json.dump(sorted(sys.modules), f)
"""

# Never needed to build the parser, print help or refuse an option.
ROS = ('rclpy', 'rosidl_runtime_py', 'std_msgs', 'geometry_msgs', 'visualization_msgs')
HEAVY = ('scipy', 'matplotlib', *ROS, 'mcap', 'mcap_ros2', 'foxglove', 'textual')
PARSER_FORBIDDEN = (
    *HEAVY,
    'numpy',
    'yaml',
    'vehicle_sim.scenario',
    'vehicle_sim.params',
    'vehicle_sim.runner',
    'vehicle_sim.launcher.sessions',
)
# `scenarios` reads the listed fields of the scenario files (yaml), builds no scenario (numpy:
# the tyre models the vehicles name, the controllers' paths).
SCENARIOS_FORBIDDEN = (
    *HEAVY,
    'numpy',
    'vehicle_sim.scenario',
    'vehicle_sim.params',
    'vehicle_sim.analysis.plots',
    'vehicle_sim.launcher.sessions',
)

BAG_ACTIONS = (['bag', 'info', '--help'], ['bag', 'recover', '--help'])
REFUSED = (
    ['run', '--rate'],  # an option without its value
    ['run', 'ex4_braking', '--rate', '-1'],  # a value out of range (checked by its type)
    ['nope'],  # no such command
    [],  # no command
    ['analyse'],  # a positional argument missing
    ['report', '--engine', 'warp'],  # not among the choices
)


def loaded(tmp_path: Path, argv: list[str]) -> tuple[int, str, list[str]]:
    """(exit code, stderr, modules loaded at exit) of ``vehicle-sim ARGV`` in a fresh Python."""
    out = tmp_path / 'modules.json'
    done = subprocess.run(
        [sys.executable, '-c', WRAPPER, str(out), *argv],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    return done.returncode, done.stderr, json.loads(out.read_text())


def imported(modules: list[str], forbidden: tuple[str, ...]) -> list[str]:
    """The entries of ``forbidden`` that ``modules`` holds (a package or any module in it)."""
    return [f for f in forbidden if any(m == f or m.startswith(f + '.') for m in modules)]


@pytest.mark.parametrize(
    'argv',
    [['--help'], *([name, '--help'] for name in SUBCOMMANDS), *BAG_ACTIONS],
    ids=' '.join,
)
def test_help_imports_no_work_module(tmp_path: Path, argv: list[str]) -> None:
    code, err, modules = loaded(tmp_path, argv)
    assert code == 0, err
    assert imported(modules, PARSER_FORBIDDEN) == []


@pytest.mark.parametrize('argv', REFUSED, ids=lambda argv: ' '.join(argv) or 'no-command')
def test_a_refused_option_is_refused_before_any_work_is_imported(
    tmp_path: Path, argv: list[str]
) -> None:
    code, err, modules = loaded(tmp_path, argv)
    assert code == 2, err
    assert 'error: ' in err and 'Traceback' not in err, err
    assert imported(modules, PARSER_FORBIDDEN) == []


def test_scenarios_lists_without_the_science_stack_or_ros(tmp_path: Path) -> None:
    code, err, modules = loaded(tmp_path, ['scenarios'])
    assert code == 0, err
    assert imported(modules, SCENARIOS_FORBIDDEN) == []


def test_a_command_imports_its_work_when_it_runs(tmp_path: Path) -> None:
    """The wrapper sees what a command loads: ``simulate`` runs the in-process runner (so the
    checks above would see a work module imported to build the parser)."""
    code, err, modules = loaded(tmp_path, ['simulate', 'ex4_step_steer_small'])
    assert code == 0, err
    assert imported(modules, PARSER_FORBIDDEN) != []
    assert 'vehicle_sim.runner' in modules
