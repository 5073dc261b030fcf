"""Where a round of bench_batch.py goes: the compiled kernel against everything around it.

Usage: ./vsim python benchmarks/profile_batch.py [--cases 1000] [--duration 10]
       [--block-cases 8] [--rounds 3]

The benchmark's batch round (``iter_batch`` over bench_batch's variants, each case's rows
consumed as bench_batch consumes them), pinned to one CPU, with the engine's pieces wrapped in
CPU-time counters: building the vehicle models, packing the cases (``_pack``), the arrays of a
block (``_step`` without the kernel), the kernel call (``batch_kernel.run_block``), the
consumer, and the rest (the generator, ``SimResult``); minor page faults of the round. Then the
kernel alone: ``run_block`` again and again on one block's packed arrays, into the same rows
(warm). Prints each part in ms a round and ns a case-step, the best round of ``--rounds``.
"""

from __future__ import annotations

import os

for _name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ[_name] = '1'

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Sequence  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from bench_batch import consume, variants  # noqa: E402

from vehicle_sim.params import VehicleParams  # noqa: E402
from vehicle_sim.physics import batch, batch_kernel  # noqa: E402
from vehicle_sim.physics.batch import BLOCK_CASES, iter_batch  # noqa: E402
from vehicle_sim.physics.step import COLUMNS  # noqa: E402

PARTS = ('build', 'pack', 'arrays', 'kernel', 'consume')


class Clock:
    """CPU seconds spent inside wrapped functions, by part (nested parts subtracted)."""

    def __init__(self) -> None:
        self.spent = dict.fromkeys(PARTS, 0.0)
        self._stack: list[float] = []

    def wrap(self, part: str, func: Callable[..., Any]) -> Callable[..., Any]:
        def timed(*args: Any, **kwargs: Any) -> Any:
            self._stack.append(0.0)
            start = time.process_time()
            try:
                return func(*args, **kwargs)
            finally:
                took = time.process_time() - start
                inner = self._stack.pop()
                self.spent[part] += took - inner
                if self._stack:
                    self._stack[-1] += took

        return timed


def packed_inputs(scenarios: list, models: list) -> tuple[tuple[Any, ...], list[Any]]:
    """``run_block``'s inputs for the cases (without the rows and flags it writes), and the
    packed cases."""
    picked = zip(scenarios, models, strict=True)
    cases = [batch._pack(i, sc, m) for i, (sc, m) in enumerate(picked)]
    offsets = np.cumsum([0] + [len(c.changes) for c in cases]).astype(np.int64)
    inputs = (
        np.array([c.params for c in cases]),
        np.array([c.flags for c in cases], dtype=np.int64),
        np.array([c.start for c in cases]),
        np.array([c.rows for c in cases], dtype=np.int64),
        offsets,
        np.array([k for c in cases for k in c.changes], dtype=np.int64),
        np.array([v for c in cases for v in c.values]).reshape(-1, 3),
    )
    return inputs, cases


def kernel_alone(scenarios: list, vehicles: list, block: int, repeats: int) -> float:
    """CPU seconds of ``run_block`` over one block's packed cases, best of ``repeats``."""
    inputs, cases = packed_inputs(scenarios[:block], [v.build() for v in vehicles[:block]])
    args = (
        *inputs,
        np.empty((block, max(c.rows for c in cases), len(COLUMNS))),
        np.zeros(block, dtype=np.bool_),
    )
    best = float('inf')
    for _ in range(repeats):
        start = time.process_time()
        batch_kernel.run_block(*args)
        best = min(best, time.process_time() - start)
    return best


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--cases', type=int, default=1000)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--block-cases', type=int, default=BLOCK_CASES)
    parser.add_argument('--rounds', type=int, default=3)
    args = parser.parse_args(argv)
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    scenarios, vehicles = variants(args.cases)
    scenarios = [dataclasses.replace(sc, duration=args.duration) for sc in scenarios]
    case_steps = sum(sc.steps + 1 for sc in scenarios)
    consume(next(iter_batch(scenarios[:1], vehicles=vehicles[:1]))[1])  # load the kernel
    rows: list[tuple[float, dict[str, float], int]] = []
    patched = ((VehicleParams, 'build'), (batch, '_pack'), (batch, '_step'),
               (batch_kernel, 'run_block'))  # fmt: skip
    originals = [getattr(owner, name) for owner, name in patched]
    for _ in range(args.rounds):
        clock = Clock()
        for (owner, name), part, func in zip(patched, PARTS, originals, strict=False):
            setattr(owner, name, clock.wrap(part, func))
        timed_consume = clock.wrap('consume', consume)
        faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        start = time.process_time()
        for _, outcome in iter_batch(scenarios, vehicles=vehicles, block_cases=args.block_cases):
            timed_consume(outcome)
        total = time.process_time() - start
        faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - faults
        for (owner, name), func in zip(patched, originals, strict=True):
            setattr(owner, name, func)
        rows.append((total, clock.spent, faults))
    total, spent, faults = min(rows, key=lambda row: row[0])
    ns = 1e9 / case_steps
    print(
        f'{args.cases} cases x {args.duration:g} s ({case_steps} case-steps), blocks of '
        f'{args.block_cases}, best of {args.rounds} rounds; load {os.getloadavg()[0]:.2f}'
    )
    for part in PARTS:
        print(f'  {part:8s} {spent[part] * 1e3:8.1f} ms  {spent[part] * ns:7.1f} ns/case-step')
    rest = total - sum(spent.values())
    print(f'  {"rest":8s} {rest * 1e3:8.1f} ms  {rest * ns:7.1f} ns/case-step')
    print(f'  {"round":8s} {total * 1e3:8.1f} ms  {total * ns:7.1f} ns/case-step, '
          f'{args.cases / total:.1f} cases/s; {faults} minor page faults')  # fmt: skip
    block = args.block_cases
    alone = kernel_alone(scenarios, vehicles, block, 7)
    steps = sum(sc.steps + 1 for sc in scenarios[:block])
    print(f'  kernel alone (one block, warm rows, best of 7): {alone * 1e9 / steps:.1f} '
          f'ns/case-step')  # fmt: skip
    return 0


if __name__ == '__main__':
    sys.exit(main())
