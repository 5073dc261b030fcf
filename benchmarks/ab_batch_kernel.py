"""The batch kernel alone, this tree's against another tree's, alternating in one process.

Usage: ./vsim python benchmarks/ab_batch_kernel.py --base TREE [--block-cases 8] [--repeats 40]
       [--runs 3]

Both kernels (``vehicle_sim/physics/batch_kernel.py`` of TREE and of this tree, each copied to
a temporary folder, its numba cache beside it) loaded as modules of this tree's package (so
both use this tree's ``batch_hypot``, ``fused`` and ``wheel``: refused unless TREE's
``batch_hypot.py`` equals this tree's); then, pinned to one CPU, ``run_block`` of each
on one block of bench_batch's variants (10 s each, packed once, warm rows), alternating, the
CPU time of each call. Prints per run each kernel's minimum and median in ns a case-step, the
median ratio (base / this) and whether both gave the same bytes. Nothing is written into TREE.
"""

from __future__ import annotations

import os

for _name in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
    os.environ[_name] = '1'

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import importlib.util  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from pathlib import Path  # noqa: E402
from types import ModuleType  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from bench_batch import variants  # noqa: E402
from profile_batch import packed_inputs  # noqa: E402

from vehicle_sim.physics import batch  # noqa: E402
from vehicle_sim.physics.step import COLUMNS  # noqa: E402

PHYSICS = Path(batch.__file__).resolve().parent


def load(path: Path, name: str) -> ModuleType:
    """``path`` as the module ``vehicle_sim.physics.<name>`` (relative imports: this tree's)."""
    spec = importlib.util.spec_from_file_location(f'vehicle_sim.physics.{name}', path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def block_args(block: int) -> tuple[tuple[Any, ...], int]:
    """``run_block``'s inputs for ``block`` of bench_batch's variants, 10 s each; case-steps."""
    scenarios, vehicles = variants(block)
    scenarios = [dataclasses.replace(sc, duration=10.0) for sc in scenarios]
    args, cases = packed_inputs(scenarios, [v.build() for v in vehicles])
    return args, sum(c.rows for c in cases)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--base', type=Path, required=True)
    parser.add_argument('--block-cases', type=int, default=batch.BLOCK_CASES)
    parser.add_argument('--repeats', type=int, default=40)
    parser.add_argument('--runs', type=int, default=3)
    args = parser.parse_args(argv)
    base = args.base.resolve() / 'vehicle_sim' / 'physics'
    if (base / 'batch_hypot.py').read_bytes() != (PHYSICS / 'batch_hypot.py').read_bytes():
        print(f"error: {base}/batch_hypot.py differs from this tree's", file=sys.stderr)
        return 2
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    with tempfile.TemporaryDirectory() as folder:
        kernels = {}  # each a copy in the temporary folder, its numba cache beside it
        for name, tree in (('base', base), ('this', PHYSICS)):
            copy = Path(folder) / f'ab_{name}_kernel.py'
            shutil.copyfile(tree / 'batch_kernel.py', copy)
            kernels[name] = load(copy, copy.stem)
        inputs, steps = block_args(args.block_cases)
        shape = (args.block_cases, int(inputs[3].max()), len(COLUMNS))
        outs = {name: (np.zeros(shape), np.zeros(args.block_cases, dtype=np.bool_))
                for name in kernels}  # fmt: skip
        for name, kernel in kernels.items():
            kernel.run_block(*inputs, *outs[name])  # compile or load, and touch the rows
        print(f'{args.block_cases} cases x 10 s ({steps} case-steps), {args.repeats} calls each '
              f'a run; load {os.getloadavg()[0]:.2f}')  # fmt: skip
        for run in range(args.runs):
            ns: dict[str, list[float]] = {name: [] for name in kernels}
            for _ in range(args.repeats):
                for name, kernel in kernels.items():
                    start = time.process_time()
                    kernel.run_block(*inputs, *outs[name])
                    ns[name].append((time.process_time() - start) * 1e9 / steps)
            same = outs['base'][0].tobytes() == outs['this'][0].tobytes()
            medians = {name: statistics.median(v) for name, v in ns.items()}
            print(f'  run {run + 1}: ' + ', '.join(
                f'{name} min {min(ns[name]):.1f} median {medians[name]:.1f}' for name in kernels
            ) + f' ns/case-step; base / this {medians["base"] / medians["this"]:.3f}; '
                f'same rows: {same}; load {os.getloadavg()[0]:.2f}')  # fmt: skip
    return 0


if __name__ == '__main__':
    sys.exit(main())
