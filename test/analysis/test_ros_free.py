"""The analysis commands run without ROS: ``analyse``, ``compare``, ``bag info``, ``bag recover``,
``report --engine inprocess`` and ``simulate`` import no rclpy and no ROS message package.

The slow test builds a venv with numpy, scipy, matplotlib, mcap and PyYAML only (from the package
index ``./vsim`` installs from, the pins of requirements.txt) and this package (editable, no
dependencies), runs each command there on runs made here, and compares what it prints (and
writes) with the same command here.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from vehicle_sim.analysis.bag_io import write_bag
from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.run_info import of_csv

REPO = Path(__file__).resolve().parents[2]
ROS = re.compile(r'^(rclpy|rcl_.*|rosidl_.*|ament_.*|rpyutils|.*_msgs|.*_interfaces)$')
# The command modules, and the library modules their work imports when it runs.
MODULES = (
    'vehicle_sim.cli.analyse',
    'vehicle_sim.cli.compare',
    'vehicle_sim.cli.bag',
    'vehicle_sim.cli.report',
    'vehicle_sim.cli.simulate',
    'vehicle_sim.analysis.runs',
    'vehicle_sim.analysis.compare',
    'vehicle_sim.analysis.plots',
    'vehicle_sim.bag.recover',
    'vehicle_sim.report.course',
    'vehicle_sim.inprocess',
)
BARE = ('numpy', 'mcap', 'PyYAML', 'scipy', 'matplotlib')  # requirement names


def test_the_analysis_commands_import_no_ros_module() -> None:
    code = (
        'import importlib, sys\n'
        f'for name in {MODULES!r}:\n'
        '    importlib.import_module(name)\n'
        'print("\\n".join(sorted({m.split(".")[0] for m in sys.modules})))\n'
    )
    out = subprocess.run(
        [sys.executable, '-c', code], capture_output=True, text=True, check=True
    ).stdout
    assert [name for name in out.split() if ROS.match(name)] == []


def _pins() -> list[str]:
    """The requirements.txt lines of the packages the bare venv gets."""
    lines = (REPO / 'requirements.txt').read_text().splitlines()
    pins = [line.strip() for line in lines if re.split(r'[<>=!~ ]', line.strip())[0] in BARE]
    assert len(pins) == len(BARE), pins
    return pins


def _bare_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(('AMENT_', 'PYTHON'))}
    env['MPLBACKEND'] = 'Agg'
    return env


@pytest.fixture(scope='module')
def bare(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The ``vehicle-sim`` script of a venv without ROS wheels."""
    venv = tmp_path_factory.mktemp('bare') / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', str(venv)], check=True, env=_bare_env())
    pip = [str(venv / 'bin' / 'python'), '-m', 'pip', 'install', '-q', '--no-compile']
    subprocess.run([*pip, *_pins()], check=True, env=_bare_env())
    subprocess.run([*pip, '--no-deps', '-e', str(REPO)], check=True, env=_bare_env())
    probe = subprocess.run(
        [str(venv / 'bin' / 'python'), '-c', 'import rclpy'],
        env=_bare_env(),
        stderr=subprocess.DEVNULL,
    )
    assert probe.returncode != 0, 'the bare venv has rclpy'
    return venv / 'bin' / 'vehicle-sim'


def _runs(root: Path) -> None:
    """A simulated run as a CSV and as a bag, a second bag, and a bag cut short."""
    here = Path(sys.executable).parent / 'vehicle-sim'
    for name in ('ex4_braking', 'ex4_step_steer_small'):
        csv = root / f'{name}.csv'
        subprocess.run([str(here), 'simulate', name, '--csv', str(csv)], check=True)
        write_bag(TimeSeries.from_csv(csv), root / f'{name}_bag', of_csv(csv))
    shutil.copytree(root / 'ex4_braking_bag', root / 'cut')
    (root / 'cut' / 'metadata.yaml').unlink()
    mcap = next((root / 'cut').glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])


COMMANDS = (
    ('analyse', 'ex4_braking_bag', '--out', 'figures'),
    ('compare', 'ex4_braking_bag', 'ex4_step_steer_small_bag'),
    ('bag', 'info', 'ex4_step_steer_small_bag'),
    ('bag', 'recover', 'cut'),
    ('report', '--engine', 'inprocess', '--cases', 'ex4_braking', '--out', 'report'),
)
_WALL = re.compile(r'\d+(\.\d+)? s wall|[\d.]+ s\)|real-time factor \d+|Generated \S+')


def _run(
    script: Path, root: Path, env: dict[str, str] | None = None, *, also: tuple[str, ...] = ()
) -> list[str]:
    said = []
    for command in (*COMMANDS, *([also] if also else [])):
        done = subprocess.run(
            [str(script), *command], cwd=root, env=env, capture_output=True, text=True
        )
        assert done.returncode == 0, (command, done.stderr)
        said.append(_WALL.sub('#', done.stdout))
    return said


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_the_analysis_commands_run_in_a_venv_without_ros(bare: Path, tmp_path: Path) -> None:
    _runs(tmp_path / 'here')
    shutil.copytree(tmp_path / 'here', tmp_path / 'bare')
    here = _run(Path(sys.executable).parent / 'vehicle-sim', tmp_path / 'here')
    simulate = ('simulate', 'ex4_braking', '--csv', 'ex4_braking.csv')  # as _runs did here
    there = _run(bare, tmp_path / 'bare', _bare_env(), also=simulate)
    assert there[:-1] == here
    assert 'yaw_gain' in here[0]  # analyse printed its metrics
    for written in ('ex4_braking.csv', 'report/report.html'):
        a, b = ((tmp_path / side / written).read_text() for side in ('here', 'bare'))
        assert _WALL.sub('#', a) == _WALL.sub('#', b), written
