"""Wall time of loading a scenario of N events (read, parse, vehicle, command check) and of its
command list, for several N: the time per event stays flat when loading is linear.

The scenario: 60 s at 1 ms, a steering sine over the whole run listed first, then N steps of
alternating sign at distinct times on the three channels (the order a quadratic sum suffers
most from). Usage: ./vsim python benchmarks/bench_scenario_load.py [--events N ...]
Prints, per N, the file size, the load and command-list wall times and the time per event.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path

import yaml

from vehicle_sim.scenario import load_scenario


def scenario(events: int) -> dict[str, object]:
    """A valid scenario of ``events`` step events (and one sine)."""
    raw: list[dict[str, object]] = [
        {'channel': 'steering_angle', 'type': 'sine', 'start': 0.0, 'end': 60.0,
         'amplitude': 0.01, 'frequency': 0.5},
    ]  # fmt: skip
    for i in range(events):
        channel = ('steering_angle', 'drive_torque', 'brake_torque')[i % 3]
        value = {'steering_angle': 1e-4, 'drive_torque': 1.0, 'brake_torque': 1.0}[channel]
        sign = 1.0 if (i // 3) % 2 == 0 or channel == 'brake_torque' else -1.0
        raw.append({'channel': channel, 'type': 'step', 'time': 59.0 * i / events,
                    'value': sign * value})  # fmt: skip
    return {'name': f'load_{events}', 'duration': 60.0, 'dt': 0.001, 'events': raw}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--events', type=int, nargs='+', default=[1000, 2000, 4000, 8000])
    args = parser.parse_args(argv)
    print(f'{"events":>7} {"bytes":>9} {"load s":>8} {"list s":>8} {"us/event":>9}')
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.events:
            path = Path(tmp) / f'load_{n}.yaml'
            path.write_text(yaml.safe_dump(scenario(n)))
            start = time.perf_counter()
            loaded = load_scenario(path)
            load = time.perf_counter() - start
            start = time.perf_counter()
            loaded.command_list()
            listing = time.perf_counter() - start
            per_event = 1e6 * (load + listing) / n
            size = path.stat().st_size
            print(f'{n:>7} {size:>9} {load:>8.2f} {listing:>8.2f} {per_event:>9.0f}')
            sys.stdout.flush()
    return 0


if __name__ == '__main__':
    sys.exit(main())
