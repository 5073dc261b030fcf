"""Type checking as a test, like test_lint: mypy over vehicle_sim and scenario_player (config in
mypy.ini; strict for the physics, the parameters, the markers' geometry, the scenario model,
the analysis, the manoeuvres, the bag format, the control laws and the tracks)."""

from __future__ import annotations

import configparser
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.static

STRICT = (
    'physics.*',
    'catalogue',
    'params',
    'scene',
    'scenario',
    'analysis.*',
    'manoeuvres.*',
    'bag.*',
    'control.*',
    'tracks.*',
)
STRICT_MODULES = ','.join(f'vehicle_sim.{name}' for name in STRICT)
# What `mypy --strict` turns on beyond the global section (per-module sections cannot say strict).
STRICT_FLAGS = {
    'disallow_any_generics': 'True',
    'disallow_subclassing_any': 'True',
    'disallow_untyped_calls': 'True',
    'disallow_untyped_defs': 'True',
    'disallow_incomplete_defs': 'True',
    'disallow_untyped_decorators': 'True',
    'warn_return_any': 'True',
    'implicit_reexport': 'False',
    'extra_checks': 'True',
}


@pytest.fixture(scope='module')
def config(repo_root: Path) -> configparser.ConfigParser:
    parser = configparser.ConfigParser()
    assert parser.read(repo_root / 'mypy.ini'), 'mypy.ini is missing'
    return parser


@pytest.mark.slow
def test_mypy(repo_root: Path) -> None:
    result = subprocess.run(
        [sys.executable, '-m', 'mypy'], cwd=repo_root, capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_config_checks_everything_and_the_core_strictly(config: configparser.ConfigParser) -> None:
    main = config['mypy']
    assert main['files'].replace(' ', '').split(',') == ['vehicle_sim', 'scenario_player']
    assert main['check_untyped_defs'] == 'True'
    assert main['warn_unused_ignores'] == 'True'
    assert dict(config[f'mypy-{STRICT_MODULES}']) == STRICT_FLAGS


def test_missing_imports_are_ignored_only_for_named_modules(
    config: configparser.ConfigParser,
) -> None:
    assert 'ignore_missing_imports' not in config['mypy']
    ignored = [n for n in config.sections() if config[n].getboolean('ignore_missing_imports')]
    modules = [m.strip() for name in ignored for m in name.removeprefix('mypy-').split(',')]
    assert modules, 'the ROS message packages have no type information'
    assert all(m.split('.')[0] not in ('', '*') for m in modules), modules
