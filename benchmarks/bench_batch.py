"""The batch engine against the scalar runner: 1000 variants of the Exercise-4 car, 10 s each.

Usage: ./vsim python benchmarks/bench_batch.py [--cases 1000] [--scalar 20] [--rounds 3]
       [--duration 10] [--block-cases 64] [--no-compile-time]

One core: one thread for NumPy's libraries and the process pinned to one CPU. The variants are
``ex4_step_steer_small`` with mass, both tyres' mu, entry speed and the steer step drawn at
random (seeded; some slide), ``--duration`` s each.

What it measures, the same way for both engines: every case's full rows (224 bytes a case and
step) handed to the caller, consumed (the caller reads the final row and the largest |yaw
rate| of the rows) and dropped. The batch engine: ``iter_batch`` over all cases, blocks of
``--block-cases`` whose rows array is reused (so the rounds measure stepping, not the first
touch of gigabytes of fresh pages); the scalar runner: ``runner.run`` of a subset of the cases
(``--scalar``, evenly spread), its time scaled to all cases (its time per case does not depend
on the others). Each round runs the batch first, then the subset. Prints cases per second of
each, the ratio per round (of the wall time, and of the CPU time this process got: on a loaded
machine the second is the steadier) and their medians; then, unmeasured, whether the subset's
batch rows equal the scalar rows bit for bit (and their largest per-signal deviation, max
|a - b| / max(max |b|, 1e-9)), the kernel's compile time and cached load time (each in a fresh
process: first use with an empty cache, then with that cache), and the load average.
"""

from __future__ import annotations

import os

for _name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ[_name] = '1'

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections.abc import Sequence  # noqa: E402

import numpy as np  # noqa: E402

from vehicle_sim.params import VehicleParams  # noqa: E402
from vehicle_sim.physics.batch import BLOCK_CASES, iter_batch  # noqa: E402
from vehicle_sim.physics.step import COLUMNS  # noqa: E402
from vehicle_sim.runner import SimResult, run  # noqa: E402
from vehicle_sim.scenario import Scenario, load_scenario  # noqa: E402

FLOOR = 1e-9  # the deviation's denominator floor, as test/physics/test_batch.py
R = COLUMNS.index('r')
FIRST_USE = (
    'import time; t = time.perf_counter(); import dataclasses; '
    'from vehicle_sim.physics.batch import run_batch; '
    'from vehicle_sim.scenario import load_scenario; '
    "sc = dataclasses.replace(load_scenario('ex4_step_steer_small'), duration=0.01); "
    'run_batch([sc]); print(time.perf_counter() - t)'
)


def variants(n: int, seed: int = 0) -> tuple[list[Scenario], list[VehicleParams]]:
    """n random variants of ex4_step_steer_small and its car."""
    base = load_scenario('ex4_step_steer_small')
    car = base.load_vehicle()
    rng = np.random.default_rng(seed)
    scenarios, vehicles = [], []
    for _ in range(n):
        mu = float(rng.uniform(0.8, 1.2))
        chassis = dataclasses.replace(car.chassis, mass=float(rng.uniform(1200.0, 1800.0)))
        axles = [
            dataclasses.replace(
                axle,
                blocks={**axle.blocks, 'brush': dataclasses.replace(axle.brush, mu=mu)},
            )
            for axle in (car.front_tyre, car.rear_tyre)
        ]
        vehicles.append(VehicleParams(chassis, *axles))
        steer = dataclasses.replace(base.events[0], value=float(rng.uniform(0.01, 0.08)))
        scenarios.append(
            dataclasses.replace(base, initial_u=float(rng.uniform(15.0, 25.0)), events=(steer,))
        )
    return scenarios, vehicles


def consume(result: object) -> tuple[np.ndarray, float]:
    """What the benchmark's caller keeps of a case: its final row and its largest |r|."""
    assert isinstance(result, SimResult), result
    return result.data[-1].copy(), float(np.abs(result.data[:, R]).max())


def deviation(batch: np.ndarray, scalar: np.ndarray) -> float:
    """Largest per-signal relative deviation of ``batch`` from ``scalar``."""
    scale = np.maximum(np.abs(scalar).max(axis=0), FLOOR)
    return float((np.abs(batch - scalar).max(axis=0) / scale).max())


def first_use(cache: str) -> float:
    """Seconds from importing the batch engine to its first (short) case, in a fresh process
    whose numba cache is ``cache``."""
    env = {**os.environ, 'NUMBA_CACHE_DIR': cache}
    out = subprocess.run(
        [sys.executable, '-c', FIRST_USE], env=env, check=True, capture_output=True, text=True
    )
    return float(out.stdout.split()[-1])


def check(scenarios: list[Scenario], vehicles: list[VehicleParams], subset: list[int]) -> str:
    """Whether the subset's batch rows equal the scalar runner's, and their largest deviation."""
    picked = [scenarios[i] for i in subset]
    cars = [vehicles[i] for i in subset]
    equal, worst = 0, 0.0
    for i, got in iter_batch(picked, vehicles=cars):
        assert isinstance(got, SimResult), got
        want = run(picked[i], cars[i]).data
        equal += got.data.tobytes() == want.tobytes()
        worst = max(worst, deviation(got.data, want))
    return f'{equal} of {len(subset)} bit for bit, largest deviation {worst:.3g}'


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--cases', type=int, default=1000)
    parser.add_argument('--scalar', type=int, default=20)
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--block-cases', type=int, default=BLOCK_CASES)
    parser.add_argument('--no-compile-time', action='store_true')
    args = parser.parse_args(argv)
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    scenarios, vehicles = variants(args.cases)
    scenarios = [dataclasses.replace(sc, duration=args.duration) for sc in scenarios]
    subset = list(range(0, args.cases, max(1, args.cases // args.scalar)))[: args.scalar]
    print(
        f'{args.cases} variants of ex4_step_steer_small, {args.duration:g} s each, on CPU {cpu} '
        f'(blocks of {args.block_cases}); load {os.getloadavg()[0]:.2f}'
    )
    consume(next(iter_batch(scenarios[:1], vehicles=vehicles[:1]))[1])  # load the kernel
    ratios, cpu_ratios = [], []
    for round_ in range(args.rounds):
        start, cpu_start = time.perf_counter(), time.process_time()
        for _, outcome in iter_batch(scenarios, vehicles=vehicles, block_cases=args.block_cases):
            consume(outcome)
        batch_rate = args.cases / (time.perf_counter() - start)
        batch_cpu = args.cases / (time.process_time() - cpu_start)
        start, cpu_start = time.perf_counter(), time.process_time()
        for i in subset:
            consume(run(scenarios[i], vehicles[i]))
        scalar_rate = len(subset) / (time.perf_counter() - start)
        scalar_cpu = len(subset) / (time.process_time() - cpu_start)
        ratios.append(batch_rate / scalar_rate)
        cpu_ratios.append(batch_cpu / scalar_cpu)
        print(
            f'  round {round_ + 1}: batch {batch_rate:7.1f} cases/s, scalar '
            f'{scalar_rate:6.2f} cases/s ({len(subset)} cases, scaled): ratio {ratios[-1]:.1f} '
            f'(CPU time: {cpu_ratios[-1]:.1f})'
        )
    print(
        f'  median ratio {statistics.median(ratios):.1f} (target >= 20), of the CPU time '
        f'{statistics.median(cpu_ratios):.1f}'
    )
    print(f'  the subset against the scalar runner: {check(scenarios, vehicles, subset)}')
    if not args.no_compile_time:
        with tempfile.TemporaryDirectory() as cache:
            compiled, cached = first_use(cache), first_use(cache)
        print(
            f'  first use in a fresh process (import, kernel, a 10 ms case): {compiled:.2f} s '
            f'compiling (empty cache), {cached:.2f} s from the cache'
        )
    print(f'  load average {" ".join(f"{x:.2f}" for x in os.getloadavg())}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
