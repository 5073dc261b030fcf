"""The scalar runner against the CommonRoad single-track drift model, in one run.

Usage (the CommonRoad package is a benchmark-only dependency, not in requirements.txt):

    ./vsim python -m pip install commonroad-vehicle-models
    ./vsim python benchmarks/bench_commonroad.py [--rounds N] [--vehicle 1|2]

Three runs of the same 10 s step steer at 1 ms (10001 steps), alternating, N rounds:

- ``runner``: :func:`vehicle_sim.runner.run` on ``ex4_step_steer_small`` (20 m/s, 0.02 rad
  road-wheel step at t = 1 s; the fused open-loop path);
- ``reference``: the same scenario through :func:`vehicle_sim.physics.step.step` one step at a
  time, rows to an array as the runner did before the fused path (the reference it must equal);
- ``std``: CommonRoad's ``vehicle_dynamics_std`` (its vehicle 2, BMW 320i, unless --vehicle),
  explicit Euler at 1 ms: ``x += dt f(x, u)``, state from ``init_std`` at 20 m/s, inputs (steer
  rate, acceleration) zero, the steer state set to 0.02 rad at t = 1 s (the model steers through a
  rate-limited state, so the step is applied to the state), every state kept.

Prints each one's median wall and CPU time and steps/s, and the throughput ratios: the median of
each round's ratio of CPU times (the CPU time of this process: on a machine shared with other
jobs, the wall time also counts the time the process waited for a core) and the ratio of the
median wall times.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable, Sequence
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


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--rounds', type=int, default=7)
    parser.add_argument('--vehicle', type=int, choices=(1, 2), default=2)
    args = parser.parse_args(argv)
    scenario = load_scenario(SCENARIO)
    vehicle = scenario.load_vehicle()
    steps = scenario.steps
    steer = max(c.steering_angle for c in scenario.command_list())
    at = next(k for k, c in enumerate(scenario.command_list()) if c.steering_angle == steer)
    runs: dict[str, Callable[[], object]] = {
        'runner': lambda: run(scenario, vehicle),
        'reference': reference(scenario, vehicle),
        'std': commonroad(args.vehicle, steps, scenario.dt, steer, at, scenario.initial_u),
    }
    ref = runs['reference']()
    assert isinstance(ref, np.ndarray)
    if not np.array_equal(run(scenario, vehicle).data, ref):
        sys.exit('error: the runner differs from the reference step')
    walls: dict[str, list[float]] = {name: [] for name in runs}
    cpus: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(args.rounds):
        for name, go in runs.items():
            start, cpu = time.perf_counter(), time.process_time()
            go()
            cpus[name].append(time.process_time() - cpu)
            walls[name].append(time.perf_counter() - start)
    wall = {name: statistics.median(w) for name, w in walls.items()}
    cpu = {name: statistics.median(c) for name, c in cpus.items()}
    print(
        f'{SCENARIO} and CommonRoad STD (vehicle {args.vehicle}): {steps + 1} steps of '
        f'{scenario.dt * 1e3:g} ms, {args.rounds} alternating rounds, medians'
    )
    for name in runs:
        print(
            f'  {name:9s} wall {wall[name] * 1e3:7.1f} ms, cpu {cpu[name] * 1e3:7.1f} ms: '
            f'{(steps + 1) / cpu[name]:7.0f} steps/s of CPU '
            f'({(steps + 1) / wall[name]:.0f} of wall)'
        )
    for a, b in (('runner', 'std'), ('reference', 'std'), ('runner', 'reference')):
        ratios = [cb / ca for ca, cb in zip(cpus[a], cpus[b], strict=True)]
        print(
            f'  {a} / {b} throughput: {statistics.median(ratios):.2f}x CPU (rounds '
            f'{min(ratios):.2f}-{max(ratios):.2f}), {wall[b] / wall[a]:.2f}x wall'
        )
    return 0


if __name__ == '__main__':
    sys.exit(main())
