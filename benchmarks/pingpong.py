"""Bare rclpy round trip between two processes (WaitSet + take_message, pre-serialized bytes).

``python benchmarks/pingpong.py [N]`` prints the mean and median round trip in microseconds.
It is the lockstep floor (lockstep_floor.py) with a single echo process.
"""

from __future__ import annotations

import statistics
import sys

from lockstep_floor import step_times


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 3000
    t = step_times(echoes=1, steps=n, extra_hub=0, extra_echo=0, clock=False)
    print(
        f'round trip over {n}: mean {1e6 * statistics.mean(t):.0f} us, '
        f'median {1e6 * statistics.median(t):.0f} us'
    )


if __name__ == '__main__':
    main()
