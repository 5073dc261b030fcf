"""Cost of one tick of each shipped steering law on the ISO 3888-2 double lane change.

Usage: ./vsim python benchmarks/bench_preview_driver.py [--repeat N] [--baseline SRC]
Runs iso3888_double_lane_change_preview in-process once, keeps the observation of every control
tick, then times ``update`` over all of them for the preview driver and for pure pursuit (the
same ticks, the same vehicle, each law as its shipped scenario builds it). Prints the best and
median microseconds per tick of N passes. With ``--baseline SRC`` (a checkout of other code:
``git archive REF | tar -x -C SRC``) the preview driver of SRC's
``vehicle_sim/control/preview_driver.py`` is built the same way and timed in passes alternating
with this tree's, and the largest difference of their steers over the ticks is printed.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

from vehicle_sim.control import spec as control_spec
from vehicle_sim.control.interface import Controller, Observation, observe
from vehicle_sim.physics.chassis import ChassisState
from vehicle_sim.runner import run
from vehicle_sim.scenario import load_scenario

SCENARIOS = {
    'preview_driver': 'iso3888_double_lane_change_preview',
    'path_follower': 'iso3888_double_lane_change',
}


def ticks(name: str) -> list[Observation]:
    """The observations of every control tick of ``name``'s run (the body state of row k)."""
    scenario = load_scenario(name)
    c, period = run(scenario).columns, scenario.control.period
    dt_ns = round(scenario.dt * 1e9)
    out = []
    for k in range(0, len(c['t']), period):
        state = ChassisState(*(float(c[f][k]) for f in ('u', 'v', 'r', 'x', 'y', 'yaw')))
        out.append(observe(k, dt_ns, state))
    return out


def time_law(law: Controller, obs: list[Observation], repeat: int) -> list[float]:
    """Seconds per tick of ``repeat`` passes over ``obs``."""
    per_tick = []
    for _ in range(repeat):
        law.reset()
        start = time.perf_counter()
        for o in obs:
            law.update(o)
        per_tick.append((time.perf_counter() - start) / len(obs))
    return per_tick


def baseline_module(src: Path) -> ModuleType:
    """SRC's preview driver module, loaded beside this tree's (its imports are this tree's)."""
    name = 'vehicle_sim.control._baseline_preview_driver'
    spec = importlib.util.spec_from_file_location(
        name, src / 'vehicle_sim' / 'control' / 'preview_driver.py'
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def compare(src: Path, obs: list[Observation], repeat: int) -> None:
    """Times SRC's preview driver and this tree's in alternating passes; prints both."""
    scenario = load_scenario(SCENARIOS['preview_driver'])
    spec = next(s for s in scenario.controllers if s.type == 'preview_driver')
    vehicle, sample = scenario.load_vehicle(), scenario.control.period * scenario.dt
    new = spec.build(vehicle, sample)
    current = control_spec.PreviewDriver
    control_spec.PreviewDriver = baseline_module(src).PreviewDriver  # built as the spec builds
    try:
        old = spec.build(vehicle, sample)
    finally:
        control_spec.PreviewDriver = current
    times: dict[str, list[float]] = {'baseline': [], 'new': []}
    for _ in range(repeat):
        times['baseline'] += time_law(old, obs, 1)
        times['new'] += time_law(new, obs, 1)
    for kind, per_tick in times.items():
        print(
            f'preview_driver {kind}: best {min(per_tick) * 1e6:.1f} us/tick, '
            f'median {statistics.median(per_tick) * 1e6:.1f} us/tick'
        )
    best = min(times['new']) / min(times['baseline'])
    median = statistics.median(times['new']) / statistics.median(times['baseline'])
    old.reset()
    new.reset()
    steer = max(abs(old.update(o).steering_angle - new.update(o).steering_angle) for o in obs)
    print(
        f'new / baseline: best {best:.3f}, median {median:.3f}; largest steer difference '
        f'{steer:.3g} rad'
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--repeat', type=int, default=7)
    parser.add_argument('--baseline', type=Path, help='a checkout of the code to compare with')
    args = parser.parse_args(argv)
    obs = ticks(SCENARIOS['preview_driver'])
    if args.baseline is not None:
        compare(args.baseline, obs, args.repeat)
    for kind, name in SCENARIOS.items():
        scenario = load_scenario(name)
        spec = next(s for s in scenario.controllers if s.type == kind)
        law = spec.build(scenario.load_vehicle(), scenario.control.period * scenario.dt)
        times = time_law(law, obs, args.repeat)
        print(
            f'{kind}: {len(obs)} ticks, best {min(times) * 1e6:.1f} us/tick, '
            f'median {statistics.median(times) * 1e6:.1f} us/tick'
        )
    return 0


if __name__ == '__main__':
    sys.exit(main())
