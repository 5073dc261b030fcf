"""Full-graph benchmark: steps/s and real-time factor against the bare round trip.

``./vsim python benchmarks/bench_graph.py [--runs N]`` runs, in one go: the two-process
rclpy ping-pong (benchmarks/pingpong.py); the lockstep floor (benchmarks/lockstep_floor.py:
the bare exchange a step needs, one message to two processes and two answers, nothing else);
then ex4_step_steer_small (10 s at 1 ms, rate 0) through the full graph without and with the
recorder, and `vehicle-sim analyse` on each recorded 10 s bag. It prints steps per second,
the real-time factor of the stepping loop (the chassis' own clock, start-up excluded) and of
the whole run, and the ratio of one lockstep step to one round trip and to the floor.
Discovery stays on loopback.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from vehicle_sim.cli.run import run_graph

HERE = Path(__file__).resolve().parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--runs', type=int, default=3)
    parser.add_argument('--scenario', default='ex4_step_steer_small')
    args = parser.parse_args()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_DOMAIN_ID'] = str(1 + os.getpid() % 100)

    out = subprocess.run(
        [sys.executable, str(HERE / 'pingpong.py'), '3000'],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    print(out.strip())
    median_rt_us = float(out.split('median')[1].split()[0])
    out = subprocess.run(
        [sys.executable, str(HERE / 'lockstep_floor.py'), '--echoes', '2'],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    floor_us = float(out.split('median')[1].split()[0])
    print(f'{out.strip()} = {floor_us / median_rt_us:.2f} round trips')

    analysis: list[float] = []
    for label, record in (('graph, no recorder', False), ('graph + recorder', True)):
        loops, walls, steps = [], [], 0
        for _ in range(args.runs):
            with tempfile.TemporaryDirectory() as tmp:
                bag = Path(tmp) / 'bag' if record else None
                res = run_graph(args.scenario, bag=bag)
                if bag is not None:
                    analysis.append(analyse(bag, Path(tmp) / 'analysis'))
            for warning in res.teardown:
                print(f'warning: {warning}')
            loops.append(res.loop_wall_s)
            walls.append(res.wall_s)
            steps = res.steps
        best, med = min(loops), statistics.median(loops)
        step_us = 1e6 * best / steps
        print(
            f'{label}: {steps} steps; stepping best {best:.2f} s / median {med:.2f} s -> '
            f'{steps / best:.0f} steps/s, real-time factor {res.sim_s / best:.2f} '
            f'(median {res.sim_s / med:.2f}); whole run incl. start-up median '
            f'{statistics.median(walls):.2f} s; step / round trip = {step_us:.0f} / '
            f'{median_rt_us:.0f} us = {step_us / median_rt_us:.2f}; step / lockstep floor = '
            f'{step_us / floor_us:.2f}'
        )
    print(
        f'analysis of the 10 s bag (read + resample + metrics + 12 PNGs): best '
        f'{min(analysis):.2f} s, median {statistics.median(analysis):.2f} s'
    )


def analyse(bag: Path, out: Path) -> float:
    """Wall seconds `vehicle-sim analyse BAG --out OUT` takes, in-process."""
    from vehicle_sim.cli.main import main as cli

    start = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):
        code = cli(['analyse', str(bag), '--out', str(out)])
    if code != 0:
        raise SystemExit(f'analyse failed with exit code {code}')
    return time.perf_counter() - start


if __name__ == '__main__':
    main()
