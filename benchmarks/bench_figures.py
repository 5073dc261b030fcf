"""Drawing every figure of a 10 s run (``plots.plot_all``: 12 PNGs), the previous way against
this one, alternating in one process.

Usage: ./vsim python benchmarks/bench_figures.py [--repeat N] [--scenario NAME] [--keep DIR]

The run is simulated in-process (no bag: reading is not what this measures). "before" is the
drawing of the previous release, rebuilt here: constrained layout (an extra draw and every text
measured twice), zlib level 6 and the bucket decimation to 4000 points; "after" is
``vehicle_sim.analysis.render``: the fixed layout from font metrics, level 1, four points per
pixel column. Prints CPU and wall seconds per go (medians), and the ratio of the medians.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import NDArray

from vehicle_sim import runner
from vehicle_sim.analysis import plots, render
from vehicle_sim.analysis.timeseries import COLUMNS, TimeSeries


def _old_decimate(
    x: NDArray[np.float64], y: NDArray[np.float64], max_points: int = 4000
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The previous release's decimation: per bucket of samples its min and max."""
    n = y.size
    if n <= max_points:
        return x, y
    bucket = int(np.ceil(2 * n / max_points))
    m = n // bucket * bucket
    blocks = y[:m].reshape(-1, bucket)
    base = np.arange(blocks.shape[0]) * bucket
    picks = np.sort(
        np.concatenate((base + np.argmin(blocks, axis=1), base + np.argmax(blocks, axis=1)))
    )
    picks = np.unique(np.concatenate((picks, np.arange(m, n), [0, n - 1])))
    return x[picks], y[picks]


def _old_figure(width_in: float, height_in: float, dpi: float, title: str = '') -> Figure:
    fig = Figure(figsize=(width_in, height_in), dpi=dpi, layout='constrained')
    FigureCanvasAgg(fig)
    if title:
        fig.suptitle(title)
    return fig


@contextmanager
def before() -> Iterator[None]:
    """The previous release's drawing, for the duration of the block."""
    saved = render.new_figure, render.PNG_COMPRESS_LEVEL, plots.decimate
    render.new_figure, render.PNG_COMPRESS_LEVEL = _old_figure, 6
    plots.decimate = _old_decimate  # type: ignore[assignment]
    try:
        yield
    finally:
        render.new_figure, render.PNG_COMPRESS_LEVEL, plots.decimate = saved


@contextmanager
def after() -> Iterator[None]:
    yield


def _go(ts: TimeSeries, out: Path) -> tuple[float, float]:
    cpu, wall = time.process_time(), time.perf_counter()
    plots.plot_all(ts, out)
    return time.process_time() - cpu, time.perf_counter() - wall


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--scenario', default='ex4_step_steer_small')
    parser.add_argument('--repeat', type=int, default=5)
    parser.add_argument('--keep', type=Path, help='write the figures here (before/, after/)')
    args = parser.parse_args(argv)
    result = runner.simulate(args.scenario)
    ts = TimeSeries({c: result.column(c) for c in COLUMNS}, args.scenario).resample()
    ways = {'before': before, 'after': after}
    times: dict[str, list[tuple[float, float]]] = {name: [] for name in ways}
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        for name, way in ways.items():  # warm-up: fonts, caches
            with way():
                _go(ts, root / name)
        for _ in range(args.repeat):
            for name, way in ways.items():
                with way():
                    times[name].append(_go(ts, root / name))
    print(f'{args.scenario}: {ts.n_samples} samples, {len(plots.FIGURES) + 2} figures, '
          f'{args.repeat} alternating goes')  # fmt: skip
    medians = {}
    for name, goes in times.items():
        cpu = statistics.median(c for c, _ in goes)
        wall = statistics.median(w for _, w in goes)
        medians[name] = (cpu, wall)
        print(f'  {name:6s}: CPU {cpu:6.3f} s, wall {wall:6.3f} s (median)'
              f'  CPU per go: {" ".join(f"{c:.3f}" for c, _ in goes)}')  # fmt: skip
    (cpu_b, wall_b), (cpu_a, wall_a) = medians['before'], medians['after']
    print(f'  before / after: CPU {cpu_b / cpu_a:.2f}x, wall {wall_b / wall_a:.2f}x')
    return 0


if __name__ == '__main__':
    sys.exit(main())
