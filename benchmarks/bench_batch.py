"""The batch engine against the scalar runner: 1000 variants of the Exercise-4 car, 10 s each.

Usage: ./vsim python benchmarks/bench_batch.py [--cases 1000] [--scalar 20] [--rounds 3]
       [--duration 10] [--max-cases 1024]

One core: one thread for NumPy's libraries and the process pinned to one CPU. The variants are
``ex4_step_steer_small`` with mass, both tyres' mu, entry speed and the steer step drawn at
random (seeded; some slide), ``--duration`` s each. Each round runs all cases through
``run_batch`` (all of them stepped together up to ``--max-cases``; what it measures: every
case's full rows, 224 bytes a case and step, handed back as SimResults) and then a subset of
them (``--scalar``, evenly spread) through ``runner.run``, and scales the subset's time to the
cases (the scalar runner's time per case does not depend on the others). Prints cases per second
of each, the ratio per round (of the wall time, and of the CPU time this process got: on a
loaded machine the second is the steadier) and their medians, the largest deviation of the
subset's batch rows from their scalar rows (per signal, max |a - b| / max(max |b|, 1e-9)), and
the load average.
"""

from __future__ import annotations

import os

for _name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ[_name] = '1'

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Sequence  # noqa: E402

import numpy as np  # noqa: E402

from vehicle_sim.params import VehicleParams  # noqa: E402
from vehicle_sim.physics.batch import run_batch  # noqa: E402
from vehicle_sim.runner import SimResult, run  # noqa: E402
from vehicle_sim.scenario import Scenario, load_scenario  # noqa: E402

FLOOR = 1e-9  # the deviation's denominator floor, as test/physics/test_batch.py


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


def deviation(batch: SimResult, scalar: SimResult) -> float:
    """Largest per-signal relative deviation of ``batch`` from ``scalar``."""
    a, b = batch.data, scalar.data
    scale = np.maximum(np.abs(b).max(axis=0), FLOOR)
    return float((np.abs(a - b).max(axis=0) / scale).max())


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--cases', type=int, default=1000)
    parser.add_argument('--scalar', type=int, default=20)
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--max-cases', type=int, default=1024)
    args = parser.parse_args(argv)
    cpu = min(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {cpu})
    scenarios, vehicles = variants(args.cases)
    scenarios = [dataclasses.replace(sc, duration=args.duration) for sc in scenarios]
    subset = list(range(0, args.cases, max(1, args.cases // args.scalar)))[: args.scalar]
    print(
        f'{args.cases} variants of ex4_step_steer_small, {args.duration:g} s each, on CPU {cpu} '
        f'(at most {args.max_cases} stepped together)'
    )
    ratios, cpu_ratios, worst = [], [], 0.0
    for round_ in range(args.rounds):
        start, cpu_start = time.perf_counter(), time.process_time()
        results = run_batch(scenarios, vehicles=vehicles, max_cases=args.max_cases)
        batch_rate = args.cases / (time.perf_counter() - start)
        batch_cpu = args.cases / (time.process_time() - cpu_start)
        start, cpu_start = time.perf_counter(), time.process_time()
        reference = [run(scenarios[i], vehicles[i]) for i in subset]
        scalar_rate = len(subset) / (time.perf_counter() - start)
        scalar_cpu = len(subset) / (time.process_time() - cpu_start)
        for i, ref in zip(subset, reference, strict=True):
            got = results[i]
            assert isinstance(got, SimResult), got
            worst = max(worst, deviation(got, ref))
        ratios.append(batch_rate / scalar_rate)
        cpu_ratios.append(batch_cpu / scalar_cpu)
        print(
            f'  round {round_ + 1}: batch {batch_rate:7.1f} cases/s, scalar '
            f'{scalar_rate:6.2f} cases/s ({len(subset)} cases, scaled): ratio {ratios[-1]:.1f} '
            f'(CPU time: {cpu_ratios[-1]:.1f})'
        )
        del results
    print(
        f'  median ratio {statistics.median(ratios):.1f} (target >= 20), of the CPU time '
        f'{statistics.median(cpu_ratios):.1f}'
    )
    print(f'  largest deviation of the batch rows from the scalar rows: {worst:.3g}')
    print(f'  load average {" ".join(f"{x:.2f}" for x in os.getloadavg())}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
