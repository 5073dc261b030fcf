"""`ros2 launch` against `vehicle-sim run`: the same scenario's stepping, in alternating runs.

``./vsim python benchmarks/bench_launch.py ROS2_VENV [--pairs N] [--scenario NAME]``
needs the real ros2cli and launch of Jazzy built in a venv of their own (ROS2_VENV; the recipe:
``../shared/design/real-ros2cli.md``) and this repository built with ``colcon build`` against
it (``install/`` in the repository root, or ``--workspace DIR``). Each pair runs
``vehicle-sim run SCENARIO --rate 0 --no-bag`` (this venv) and ``ros2 launch vehicle_sim
vehicle_sim.launch.py scenario:=SCENARIO rate:=0`` (no recorder either), in turn, the first
of each pair alternating, and reads the chassis' own stepping time (its loop, start-up
excluded: the ``summary`` line of `run`, the ``done:`` line of the launch). It prints each
run, each pair's ratio (launch / run stepping time, 1.0 = as fast) and their median.

``--launch-prefix PREFIX`` adds a third variant to each round, ``ros2 launch --launch-prefix
PREFIX``: an A/B of what a prefix changes. A user's prefix is left to launch, so
``--launch-prefix env`` (which runs the node in place) starts the nodes as the launch file did
before it gave each node a session of its own: all in ros2 launch's session.
Discovery stays on loopback; the domain is ROS_DOMAIN_ID when the shell sets it, else one of
this process's own. Timings move by 20-30 % on a shared machine: compare the ratios.
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import statistics
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

from bench_common import private_loopback

ROOT = Path(__file__).resolve().parents[1]
DONE = re.compile(r'\[chassis\]: done: (\d+) steps, ([\d.]+) s sim in ([\d.]+) s wall')
LOGS = re.compile(r'logs (\S+)\s*$', re.MULTILINE)


class Stepping(NamedTuple):
    """One run's chassis loop: steps, sim seconds, wall seconds."""

    steps: int
    sim_s: float
    wall_s: float

    @property
    def factor(self) -> float:
        """Real-time factor of the stepping loop."""
        return self.sim_s / self.wall_s


def run_once(scenario: str) -> Stepping:
    """``vehicle-sim run SCENARIO --rate 0 --no-bag`` in this venv, its chassis' summary."""
    exe = Path(sys.executable).with_name('vehicle-sim')
    argv = [str(exe), 'run', scenario, '--rate', '0', '--no-bag', '--quiet']
    out = subprocess.run(argv, check=True, capture_output=True, text=True).stdout
    found = LOGS.search(out)
    if found is None:
        raise SystemExit(f'vehicle-sim run: no "logs DIR" in its output: {out!r}')
    for line in (Path(found[1]) / 'chassis.stdout').read_text().splitlines():
        if line.startswith('summary '):
            fields = dict(item.split('=') for item in line.split()[1:])
            return Stepping(int(fields['steps']), float(fields['sim']), float(fields['wall']))
    raise SystemExit(f'vehicle-sim run: no summary line in {found[1]}/chassis.stdout')


def launch_once(venv: Path, workspace: Path, scenario: str, prefix: str | None) -> Stepping:
    """``ros2 launch vehicle_sim vehicle_sim.launch.py scenario:=S rate:=0`` from ``venv``
    with ``workspace/install`` sourced (``--launch-prefix prefix`` unless None)."""
    options = f'--launch-prefix {shlex.quote(prefix)} ' if prefix is not None else ''
    script = (
        f'. {shlex.quote(str(venv / "bin" / "activate"))} && '
        f'. {shlex.quote(str(workspace / "install" / "setup.bash"))} && '
        f'exec ros2 launch {options}vehicle_sim vehicle_sim.launch.py '
        f'scenario:={shlex.quote(scenario)} rate:=0'
    )
    env = {**os.environ, 'AMENT_PREFIX_PATH': str(venv)}
    for name in ('VIRTUAL_ENV', 'PYTHONPATH'):  # the launch's own, not this venv's
        env.pop(name, None)
    done = subprocess.run(
        ['bash', '-c', script], env=env, capture_output=True, text=True, check=False
    )
    found = DONE.search(done.stdout + done.stderr)
    if done.returncode != 0 or found is None:
        tail = (done.stdout + done.stderr)[-2000:]
        raise SystemExit(f'ros2 launch exited {done.returncode} without "done:": {tail}')
    return Stepping(int(found[1]), float(found[2]), float(found[3]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('venv', type=Path, help='the venv with ros2cli, launch and launch_ros')
    parser.add_argument('--workspace', type=Path, default=ROOT, help='holds install/ (colcon)')
    parser.add_argument('--pairs', type=int, default=3)
    parser.add_argument('--scenario', default='ex4_braking')
    parser.add_argument('--launch-prefix', default=None, help='a third variant: this prefix')
    args = parser.parse_args()
    if not os.environ.get('ROS_DOMAIN_ID'):
        private_loopback()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    variants = {
        'run': lambda: run_once(args.scenario),
        'launch': lambda: launch_once(args.venv, args.workspace, args.scenario, None),
    }
    if args.launch_prefix is not None:
        prefix = args.launch_prefix
        variants[f'launch --launch-prefix {prefix}'] = lambda: launch_once(
            args.venv, args.workspace, args.scenario, prefix
        )
    results: dict[str, list[Stepping]] = {name: [] for name in variants}
    names = list(variants)
    for i in range(args.pairs):
        order = names if i % 2 == 0 else names[::-1]
        for name in order:
            got = variants[name]()
            results[name].append(got)
            print(f'round {i + 1} {name}: {got.steps} steps in {got.wall_s:.2f} s, '
                  f'real-time factor {got.factor:.3f}', flush=True)  # fmt: skip
    base = results['run']
    for name in names[1:]:
        ratios = [b.wall_s / a.wall_s for a, b in zip(base, results[name], strict=True)]
        shown = ', '.join(f'{r:.2f}' for r in ratios)
        median = statistics.median(ratios)
        print(f'{name} / run stepping time per round: {shown}; median {median:.2f}')


if __name__ == '__main__':
    main()
