"""Start-up of ``vehicle-sim``: wall time of ``--help``, ``scenarios``, refused options and each
command's ``--help``, each a fresh ``python -m vehicle_sim.cli.main``, in alternating rounds.

Every round runs every case once, in the same order (the floor ``python -c pass`` and
``import vehicle_sim`` among them), so the machine's load moves them all alike; the script
prints each case's median and range over the rounds, and its ratio to the floor. With
``--baseline SRC`` (a checkout of other code: ``git archive REF | tar -x -C SRC``) every case
also runs with that code first on ``PYTHONPATH``, alternating with this tree's, and the table
adds the baseline's median and the ratio new / baseline.

Usage: ./vsim python benchmarks/bench_startup.py [--rounds N] [--baseline SRC]
Starts no ROS graph (no DDS): only parsing, help and the scenario listing run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

from vehicle_sim.cli.main import SUBCOMMANDS

CLI = [sys.executable, '-m', 'vehicle_sim.cli.main']
FLOOR = 'python -c pass'
CASES: dict[str, list[str]] = {
    FLOOR: [sys.executable, '-c', 'pass'],
    'import vehicle_sim': [sys.executable, '-c', 'import vehicle_sim'],
    '--help': [*CLI, '--help'],
    'scenarios': [*CLI, 'scenarios'],
    'run --rate (refused: no value)': [*CLI, 'run', '--rate'],
    'nope (refused: no such command)': [*CLI, 'nope'],
    **{f'{name} --help': [*CLI, name, '--help'] for name in SUBCOMMANDS},
}


# Where the cases run: not a source tree, which `python -c` would put first on the path.
CWD = tempfile.gettempdir()


def wall(argv: list[str], env: dict[str, str]) -> float:
    """Wall time [s] of one run of ``argv`` (its output discarded)."""
    start = time.perf_counter()
    subprocess.run(
        argv, env=env, cwd=CWD, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False
    )
    return time.perf_counter() - start


def environments(baseline: Path | None) -> dict[str, dict[str, str]]:
    """This tree's environment and, with ``baseline``, one with that code first on the path."""
    envs = {'new': dict(os.environ)}
    if baseline is not None:
        path = os.pathsep.join(filter(None, [str(baseline), os.environ.get('PYTHONPATH')]))
        envs['baseline'] = {**os.environ, 'PYTHONPATH': path}
        where = [sys.executable, '-c', 'import vehicle_sim; print(vehicle_sim.__file__)']
        found = subprocess.run(
            where, env=envs['baseline'], cwd=CWD, capture_output=True, text=True, check=False
        )
        if not found.stdout.startswith(str(baseline.resolve())):
            sys.exit(f'error: --baseline {baseline}: vehicle_sim comes from {found.stdout!r}')
    return envs


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rounds', type=int, default=7, help='rounds of every case (7)')
    parser.add_argument('--baseline', type=Path, help='a checkout of the code to compare with')
    args = parser.parse_args(argv)
    envs = environments(args.baseline)
    times: dict[tuple[str, str], list[float]] = {(c, e): [] for c in CASES for e in envs}
    for _ in range(args.rounds):
        for case, command in CASES.items():
            for env_name, env in envs.items():
                times[case, env_name].append(wall(command, env))
    floor = statistics.median(times[FLOOR, 'new'])
    header = f'{"case":34s} {"median s":>9} {"range s":>13} {"/ floor":>8}'
    print(header + (f' {"baseline s":>11} {"new/base":>9}' if args.baseline else ''))
    for case in CASES:
        new = times[case, 'new']
        med = statistics.median(new)
        line = f'{case:34s} {med:9.3f} {min(new):6.3f}-{max(new):6.3f} {med / floor:8.2f}'
        if args.baseline:
            base = statistics.median(times[case, 'baseline'])
            line += f' {base:11.3f} {med / base:9.2f}'
        print(line)
    load = os.getloadavg()[0]
    print(f'{args.rounds} rounds; load average {load:.1f} on {os.cpu_count()} CPUs at the end')
    return 0


if __name__ == '__main__':
    sys.exit(main())
