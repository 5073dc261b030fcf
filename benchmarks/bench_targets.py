"""Issue 21's targets in one run: each target's own benchmark, then one table of the results.

Usage: ./vsim python benchmarks/bench_targets.py [--rounds N] [--report] [--ros2-venv DIR]

Runs, one after the other on this machine (so compare the ratios, which each script takes from
alternating runs of its own):
- ``bench_startup.py``: ``--help``, ``scenarios`` and a refused option [s] (target < 0.3 s);
- ``bench_analysis.py``: ``analyse`` of a 10 s bag, every stage [s] (target <= 1 s);
- ``bench_recording.py``: the graph's real-time factor with the recorder hosted in the chassis
  and as a process, over the same graph without a bag (target >= 0.85);
- ``bench_commonroad.py``: the in-process runner's throughput over CommonRoad's STD model
  (target >= 3; needs ``./vsim python -m pip install commonroad-vehicle-models``);
- with ``--report``: ``bench_report.py``, the 41 in-process cases, ``--jobs 2`` over one
  process (minutes);
- with ``--ros2-venv DIR`` (the real ros2cli and launch, ``../shared/design/real-ros2cli.md``):
  ``bench_launch.py``, ``ros2 launch`` over ``vehicle-sim run`` stepping time (target ~1).
Each script's own output is echoed; the table at the end reads the figures off it.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

HERE = Path(__file__).resolve().parent
Check = tuple[str, str, Callable[[str], float | None], str, Callable[[float], bool]]


def _number(pattern: str) -> Callable[[str], float | None]:
    def read(out: str) -> float | None:
        found = re.findall(pattern, out, flags=re.M)
        return float(found[-1]) if found else None

    return read


def _run(script: str, *argv: str) -> str:
    """The script's stdout and stderr (echoed as it ran)."""
    print(f'\n===== {script} {" ".join(argv)}', flush=True)
    done = subprocess.run(
        [sys.executable, str(HERE / script), *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        check=False,
    )
    print(done.stdout, end='', flush=True)
    return done.stdout


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rounds', type=int, default=3, help='rounds of each script (3)')
    parser.add_argument('--report', action='store_true', help='also the full report (minutes)')
    parser.add_argument('--ros2-venv', type=Path, help='a venv with the real ros2cli, launch')
    args = parser.parse_args()
    n = str(args.rounds)
    out = {
        'startup': _run('bench_startup.py', '--rounds', n),
        'analysis': _run('bench_analysis.py', '--repeats', n),
        'recording': _run('bench_recording.py', '--runs', n),
        'commonroad': _run('bench_commonroad.py', '--rounds', n),
    }
    checks: list[Check] = [
        ('startup', '--help [s]', _number(r'^--help\s+([\d.]+)'), '< 0.3', lambda v: v < 0.3),
        (
            'startup',
            'scenarios [s]',
            _number(r'^scenarios\s+([\d.]+)'),
            '< 0.3',
            lambda v: v < 0.3,
        ),
        (
            'startup',
            'refused option [s]',
            _number(r'^run --rate \(refused: no value\)\s+([\d.]+)'),
            '< 0.3',
            lambda v: v < 0.3,
        ),
        (
            'analysis',
            'analyse, 10 s bag [s]',
            _number(r'^new\s.*\s([\d.]+)$'),
            '<= 1',
            lambda v: v <= 1,
        ),
        (
            'recording',
            'hosted recorder / no bag',
            _number(r'hosted: real-time factor median [\d.]+ \([^)]*\), / no bag ([\d.]+)'),
            '>= 0.85',
            lambda v: v >= 0.85,
        ),
        (
            'recording',
            'recorder process / no bag',
            _number(r'process: real-time factor median [\d.]+ \([^)]*\), / no bag ([\d.]+)'),
            "(today's)",
            lambda v: True,
        ),
        (
            'commonroad',
            'runner / CommonRoad STD',
            _number(r'runner / std throughput: ([\d.]+)x CPU'),
            '>= 3',
            lambda v: v >= 3,
        ),
    ]
    if args.report:
        out['report'] = _run('bench_report.py', '--jobs', '2')
        checks.append(
            (
                'report',
                'report, one process / two workers',
                _number(r'ratio[^\n]*?([\d.]+)x'),
                '(with the runner: >= 3)',
                lambda v: True,
            )
        )
    if args.ros2_venv:
        out['launch'] = _run('bench_launch.py', str(args.ros2_venv), '--pairs', n)
        checks.append(
            (
                'launch',
                'ros2 launch / run stepping',
                _number(r'median ([\d.]+)$'),
                '~1',
                lambda v: v <= 1.1,
            )
        )
    print('\n| target | measured | wanted | met |\n|---|---|---|---|')
    for key, what, read, wanted, met in checks:
        value = read(out[key])
        shown = 'not found' if value is None else f'{value:g}'
        verdict = '?' if value is None else ('yes' if met(value) else 'no')
        print(f'| {what} | {shown} | {wanted} | {verdict} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
