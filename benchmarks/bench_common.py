"""What the graph benchmarks share: their ROS environment and their child benchmarks."""

from __future__ import annotations

import os
import re
import runpy
import statistics
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

HERE = Path(__file__).resolve().parent


def private_loopback() -> None:
    """Discovery on loopback only and a domain of this process's own, for it and its children.

    Forced, not defaulted: a shell's own ROS_DOMAIN_ID would let two benchmarks hear each other.
    """
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_DOMAIN_ID'] = str(1 + os.getpid() % 100)


def start_nodes_through(script: Path) -> None:
    """Make the launcher start every node as ``python <script> --node <module> <ros args>``.

    ``script`` then wraps what it measures and calls :func:`run_module_as_main`; the nodes'
    own code runs unchanged.
    """
    from vehicle_sim.launcher import NodeSpec, processes

    plain = processes.command_line

    def command_line(node: NodeSpec) -> list[str]:
        argv = plain(node)  # [python, -m, module, ...]
        return [argv[0], str(script), '--node', *argv[2:]]

    processes.command_line = command_line  # what Graph.start calls


def run_module_as_main(module: str, argv: list[str]) -> None:
    """Run ``module`` as ``python -m module argv`` would, in this process."""
    sys.argv = [module, *argv]
    runpy.run_module(module, run_name='__main__', alter_sys=True)


class Timing(NamedTuple):
    """A child benchmark's output line and the times it printed [us]."""

    line: str
    mean_us: float
    median_us: float


def run_child(script: str, *args: str) -> Timing:
    """Run ``benchmarks/<script> args`` (pingpong.py, lockstep_floor.py) and read its times.

    A child process, so that the caller's rclpy (or lack of it) is not touched. The script
    prints ``mean <N> us, median <M> us``.
    """
    out = subprocess.run(
        [sys.executable, str(HERE / script), *args],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    found = re.search(r'mean (\d+) us, median (\d+) us', out)
    if found is None:
        raise SystemExit(f'{script}: no "mean .. us, median .. us" in its output: {out!r}')
    return Timing(out, float(found[1]), float(found[2]))


def round_trip(samples: list[Timing], when: str) -> tuple[float, str]:
    """(round trip [us] to compare a step with, a line reporting it); ``when`` they ran.

    The round trip is the median of the ping-pongs' means.

    Means, because a graph step is measured as a mean (stepping time / steps); several
    ping-pongs interleaved with the graph runs, because the round trip itself drifts by
    20-30 % over minutes here.
    """
    rt_us = statistics.median(s.mean_us for s in samples)
    means = ', '.join(f'{s.mean_us:.0f}' for s in samples)
    return rt_us, f'round trip (ping-pong means, {when}): {means} us -> median {rt_us:.0f} us'


TICK = os.sysconf('SC_CLK_TCK')


def thread_counters(pid: int) -> dict[str, tuple[float, int, int]]:
    """{thread name: (cpu s, voluntary, involuntary switches)} of one process, summed by name."""
    out: dict[str, tuple[float, int, int]] = {}
    for task in Path(f'/proc/{pid}/task').iterdir():
        try:
            stat = (task / 'stat').read_text()
            status = (task / 'status').read_text()
        except OSError:
            continue
        name = stat[stat.index('(') + 1 : stat.rindex(')')]
        name = 'dds.shm' if name.startswith('dds.shm') else name
        fields = stat[stat.rindex(')') + 2 :].split()
        cpu = (int(fields[11]) + int(fields[12])) / TICK
        vol = int(status.split('voluntary_ctxt_switches:')[1].split()[0])
        invol = int(status.split('nonvoluntary_ctxt_switches:')[1].split()[0])
        c, v, i = out.get(name, (0.0, 0, 0))
        out[name] = (c + cpu, v + vol, i + invol)
    return out
