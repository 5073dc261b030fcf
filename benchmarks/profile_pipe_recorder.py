"""The piped recorder's per-message cost, without the graph: a captured pipe stream replayed.

``./vsim python benchmarks/profile_pipe_recorder.py BAG [--profile 25] [--repeat 3]`` frames
the messages of the piped topics of ``BAG`` (a bag of ``vehicle-sim run``, in its file order)
into the stream the chassis writes (:class:`~vehicle_sim.recorder.pipe.FrameWriter`), then
feeds it, 64 KiB per read as the recorder process reads its pipe, to the recorder process's
own pieces in this process, single-threaded (so that cProfile sees all of it): the pipe
source's decoding into a :class:`~vehicle_sim.recorder.node.Recorder` (its feed, log times,
gaps, flow control, the bag writer, compression). It prints the CPU time per message and per
step of each repeat; with ``--profile N`` the N functions of most own time under cProfile and
the cumulative time of the parts (the recorder's own Python, the bag writer, mcap's Writer,
compression). The 4 per-step topics the recorder reads from DDS are not in the stream.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import tempfile
import time
from pathlib import Path

from bench_common import private_loopback

from vehicle_sim.graph.dds import use_profile

private_loopback()
use_profile()

import rclpy  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402

from vehicle_sim.bag.reader import BagReader  # noqa: E402
from vehicle_sim.graph import messages, topics  # noqa: E402
from vehicle_sim.recorder.node import Recorder  # noqa: E402
from vehicle_sim.recorder.pipe import FrameReader, FrameWriter  # noqa: E402
from vehicle_sim.recorder.pipe_recorder import READ_BYTES, PipeSource  # noqa: E402
from vehicle_sim.recorder.piped import PIPED  # noqa: E402

PARTS = {
    'the whole replay': 'replay',
    'bag writer (BagWriter.write)': 'writer.py:.*\\(write\\)',
    "mcap's Writer.add_message": 'mcap/writer.py:.*\\(add_message\\)',
    'chunk compression': 'compress',
    'pipe decoding (FrameReader.feed)': 'pipe.py:.*\\(feed\\)',
}


def capture(bag: Path, out: Path) -> tuple[int, str]:
    """Frame the piped topics' messages of ``bag`` into the file ``out``; the step count and
    the run id."""
    fd = os.open(out, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    writer = FrameWriter(fd, PIPED)
    steps, run_id = 0, ''
    with BagReader(bag) as reader:
        for topic, _, _, data in reader.messages(set(PIPED)):
            writer.put(topic, bytes(data))
            steps += topic == topics.CLOCK
            if topic == topics.TYRE_INPUTS and not run_id:
                run_id = messages.label_run(bytes(data))
    writer.close()
    return steps, run_id


def replay(stream: bytes, output: Path, run_id: str) -> tuple[int, float]:
    """Feed ``stream`` to a recorder writing ``output``; the messages written and the CPU
    time [s] of the feeding (the recorder's start and its bag's finalizing excluded)."""
    reader = FrameReader()
    reader.feed(stream[:READ_BYTES])
    assert reader.names is not None
    node = Recorder(
        parameter_overrides=[
            Parameter('output', value=str(output)),
            Parameter('run_id', value=run_id),
        ],
        use_global_arguments=False,
        fed=reader.names,
    )
    source = PipeSource(-1, FrameReader(), node.feed)
    feed = source._reader.feed
    cpu0 = time.process_time()
    for at in range(0, len(stream), READ_BYTES):
        source._put(feed(stream[at : at + READ_BYTES]))
        node.spin_once(0.0)
    while node.spin_once(0.0):
        pass
    cpu = time.process_time() - cpu0
    written = node.messages_written
    node.destroy_node()
    return written, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('bag', type=Path)
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--profile', type=int, default=0, help='top functions to print')
    args = parser.parse_args()
    rclpy.init()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / 'stream'
        steps, run_id = capture(args.bag, path)
        stream = path.read_bytes()
        for i in range(args.repeat):
            n, cpu = replay(stream, Path(tmp) / f'bag{i}', run_id)
            print(f'repeat {i + 1}: {n} messages, {steps} steps: {cpu / n * 1e6:.2f} us CPU '
                  f'per message, {cpu / steps * 1e6:.0f} us per step')  # fmt: skip
        if args.profile:
            prof = cProfile.Profile()
            prof.runcall(replay, stream, Path(tmp) / 'profiled', run_id)
            stats = pstats.Stats(prof)
            stats.sort_stats('tottime').print_stats(args.profile)
            total = max(v[3] for v in stats.stats.values())  # type: ignore[attr-defined]
            for label, pattern in PARTS.items():
                found = stats.get_print_list([pattern])[1]
                cum = sum(stats.stats[f][3] for f in found[:1])  # type: ignore[attr-defined]
                print(f'{label}: {cum:.2f} s of {total:.2f} s (profiler on)')
    rclpy.shutdown()


if __name__ == '__main__':
    main()
