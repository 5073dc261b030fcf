"""The scalar runner against the CommonRoad single-track drift model, in one run.

Usage (the CommonRoad package is a benchmark-only dependency, not in requirements.txt):

    ./vsim python -m pip install commonroad-vehicle-models
    ./vsim python benchmarks/bench_commonroad.py [--rounds N] [--vehicle 1|2] [--base TREE]

Three runs of the same 10 s step steer at 1 ms (10001 steps), alternating, N rounds:

- ``runner``: :func:`vehicle_sim.runner.run` on ``ex4_step_steer_small`` (20 m/s, 0.02 rad
  road-wheel step at t = 1 s; the fused open-loop path);
- ``reference``: the same scenario through :func:`vehicle_sim.physics.step.step` one step at a
  time, rows to an array as the runner did before the fused path (the reference it must equal);
- ``std``: CommonRoad's ``vehicle_dynamics_std`` (its vehicle 2, BMW 320i, unless --vehicle),
  explicit Euler at 1 ms: ``x += dt f(x, u)``, state from ``init_std`` at 20 m/s, inputs (steer
  rate, acceleration) zero, the steer state set to 0.02 rad at t = 1 s (the model steers through a
  rate-limited state, so the step is applied to the state), every state kept;
- ``base`` (with ``--base TREE``, another checkout such as main's): ``runner.run`` of that tree,
  in a child process that imports ``vehicle_sim`` from TREE (``PYTHONPATH``) and runs once per
  round when asked, in its turn after the others (its CPU time is its own process time).

Prints each one's median wall and CPU time and steps/s, and the throughput ratios: the median of
each round's ratio of CPU times (the CPU time of this process: on a machine shared with other
jobs, the wall time also counts the time the process waited for a core) and the ratio of the
median wall times.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vehicle_sim.physics.step import COLUMNS, initial_state, step
from vehicle_sim.runner import run
from vehicle_sim.scenario import load_scenario

SCENARIO = 'ex4_step_steer_small'


def commonroad(vehicle: int, steps: int, dt: float, steer: float, at: int, u0: float) -> Any:
    """A run of CommonRoad's STD model: a function that steps it and returns its states."""
    try:
        from vehiclemodels.init_std import init_std
        from vehiclemodels.vehicle_dynamics_std import vehicle_dynamics_std
        from vehiclemodels.vehicle_parameters import setup_vehicle_parameters
    except ImportError:
        sys.exit(
            'error: commonroad-vehicle-models is not installed: '
            './vsim python -m pip install commonroad-vehicle-models'
        )
    p = setup_vehicle_parameters(vehicle_id=vehicle)

    def go() -> list[list[float]]:
        x = init_std([0.0, 0.0, 0.0, u0, 0.0, 0.0, 0.0], p)
        inputs = [0.0, 0.0]
        states = [x]
        for k in range(steps):
            if k == at:
                x[2] = steer
            f = vehicle_dynamics_std(x, inputs, p)
            x = [xi + dt * fi for xi, fi in zip(x, f, strict=True)]
            states.append(x)
        return states

    return go


def timed(go: Callable[[], object]) -> Callable[[], float]:
    """``go`` as a function returning the CPU time [s] of this process it took."""

    def timed_go() -> float:
        cpu = time.process_time()
        go()
        return time.process_time() - cpu

    return timed_go


def reference(scenario: Any, vehicle: Any) -> Callable[[], np.ndarray]:
    """The scenario stepped by the reference step function, one step at a time."""
    model = vehicle.build()
    commands = scenario.command_list()
    dt = scenario.dt

    def go() -> np.ndarray:
        state = initial_state(model, scenario.initial_u, 0.0, 0.0, commands[0].steering_angle)
        rows = []
        for k, cmd in enumerate(commands):
            state, row = step(model, state, cmd, k * dt, dt)
            rows.append(row)
        data = np.empty((len(rows), len(COLUMNS)))
        data[:] = rows
        return data

    return go


def serve_runner() -> int:
    """The child of ``--base``: prints where vehicle_sim is and the SHA-256 of a run's rows, then
    per input line one run's CPU time [s] (the run's bytes checked against the first run's)."""
    import vehicle_sim

    scenario = load_scenario(SCENARIO)
    vehicle = scenario.load_vehicle()
    first = run(scenario, vehicle).data.tobytes()
    print(vehicle_sim.__file__, hashlib.sha256(first).hexdigest(), flush=True)
    for _ in sys.stdin:
        cpu = time.process_time()
        data = run(scenario, vehicle).data
        print(time.process_time() - cpu, flush=True)
        assert data.tobytes() == first
    return 0


def base_runner(tree: Path, rows: np.ndarray) -> Callable[[], float]:
    """A run of ``tree``'s runner in a child process: a function returning its CPU time [s];
    prints whether its rows are this tree's ``rows``, byte for byte."""
    env = {**os.environ, 'PYTHONPATH': str(tree)}
    cmd = [sys.executable, __file__, '--serve-runner']
    pipe = subprocess.PIPE
    child = subprocess.Popen(cmd, env=env, stdin=pipe, stdout=pipe, text=True)
    assert child.stdin is not None and child.stdout is not None
    path, digest = child.stdout.readline().split()
    if tree.resolve() not in Path(path).resolve().parents:
        sys.exit(f'error: --base {tree}: the child imported vehicle_sim from {path}')
    same = digest == hashlib.sha256(rows.tobytes()).hexdigest()
    answer = 'yes' if same else 'NO'
    print(f'base {tree}: the same rows as this tree, byte for byte: {answer}')
    stdin, stdout = child.stdin, child.stdout

    def go() -> float:
        stdin.write('go\n')
        stdin.flush()
        return float(stdout.readline())

    return go


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rounds', type=int, default=7)
    parser.add_argument('--vehicle', type=int, choices=(1, 2), default=2)
    parser.add_argument('--base', type=Path, help='another checkout whose runner runs too')
    parser.add_argument('--serve-runner', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.serve_runner:
        return serve_runner()
    scenario = load_scenario(SCENARIO)
    vehicle = scenario.load_vehicle()
    steps = scenario.steps
    steer = max(c.steering_angle for c in scenario.command_list())
    at = next(k for k, c in enumerate(scenario.command_list()) if c.steering_angle == steer)
    go_ref = reference(scenario, vehicle)
    ref, rows = go_ref(), run(scenario, vehicle).data
    if not np.array_equal(rows, ref):
        sys.exit('error: the runner differs from the reference step')
    runs: dict[str, Callable[[], float]] = {
        'runner': timed(lambda: run(scenario, vehicle)),
        'reference': timed(go_ref),
        'std': timed(commonroad(args.vehicle, steps, scenario.dt, steer, at, scenario.initial_u)),
    }
    if args.base is not None:
        runs['base'] = base_runner(args.base, rows)
    load = os.getloadavg()[0]
    walls: dict[str, list[float]] = {name: [] for name in runs}
    cpus: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(args.rounds):
        for name, go in runs.items():
            start = time.perf_counter()
            cpus[name].append(go())
            walls[name].append(time.perf_counter() - start)
    wall = {name: statistics.median(w) for name, w in walls.items()}
    cpu = {name: statistics.median(c) for name, c in cpus.items()}
    print(
        f'{SCENARIO} and CommonRoad STD (vehicle {args.vehicle}): {steps + 1} steps of '
        f'{scenario.dt * 1e3:g} ms, {args.rounds} alternating rounds, medians; load average '
        f'{load:.1f} at the start, {os.getloadavg()[0]:.1f} at the end'
    )
    for name in runs:
        print(
            f'  {name:9s} wall {wall[name] * 1e3:7.1f} ms, cpu {cpu[name] * 1e3:7.1f} ms: '
            f'{(steps + 1) / cpu[name]:7.0f} steps/s of CPU '
            f'({(steps + 1) / wall[name]:.0f} of wall)'
        )
    pairs = [('runner', 'std'), ('reference', 'std'), ('runner', 'reference')]
    if args.base is not None:
        pairs += [('base', 'std'), ('runner', 'base')]
    for a, b in pairs:
        ratios = [cb / ca for ca, cb in zip(cpus[a], cpus[b], strict=True)]
        print(
            f'  {a} / {b} throughput: {statistics.median(ratios):.2f}x CPU (rounds '
            f'{min(ratios):.2f}-{max(ratios):.2f}), {wall[b] / wall[a]:.2f}x wall'
        )
    return 0


if __name__ == '__main__':
    sys.exit(main())
