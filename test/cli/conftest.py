"""A short recorded graph run of handling vehicle 2 (L = 2.2 m), shared by the CLI tests."""

from __future__ import annotations

import contextlib
import io
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
import yaml
from matplotlib.figure import Figure
from nodes.graph_helpers import fresh_domain_id

from vehicle_sim.analysis import plots
from vehicle_sim.cli.main import main

STEER_RAD = 0.035
SPEED = 20.0  # [m/s], constant: the vehicle's chassis.constant_speed
WHEELBASE_M = 2.2  # handling_vehicle2: a + b = 1.05 + 1.15 m


@dataclass(frozen=True)
class RecordedRun:
    scenario: Path  # the scenario file
    bag: Path
    code: int
    err: str


@pytest.fixture(scope='session')
def handling_v2_run(tmp_path_factory: pytest.TempPathFactory) -> RecordedRun:
    """1.2 s of handling_vehicle2 through the graph (``vehicle-sim run``), a steer step at
    0.1 s: the steady window of the metrics (the last 1 s) lies after it."""
    root = tmp_path_factory.mktemp('handling_v2')
    scenario = root / 'v2_step.yaml'
    scenario.write_text(
        yaml.safe_dump(
            {
                'name': 'v2_step',
                'duration': 1.2,
                'vehicle': 'handling_vehicle2',
                'initial': {'u': SPEED},
                'events': [
                    {'channel': 'steering_angle', 'type': 'step', 'time': 0.1, 'value': STEER_RAD}
                ],
            },
            sort_keys=False,
        )
    )
    bag = root / 'bag'
    err = io.StringIO()
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        mp.setenv('ROS_DOMAIN_ID', str(fresh_domain_id()))
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            code = main(['run', str(scenario), '--bag', str(bag), '--quiet'])
    return RecordedRun(scenario, bag, code, err.getvalue())


@pytest.fixture
def saved_figures(monkeypatch: pytest.MonkeyPatch) -> dict[Path, Figure]:
    """Every figure written through ``plots.save`` (still written), by its path: a copy as it
    was saved (the process draws its next run on the same page, ``plots.reused_page``)."""
    saved: dict[Path, Figure] = {}
    save = plots.save

    def recording(fig: Figure, path: Path) -> Path:
        saved[path] = pickle.loads(pickle.dumps(fig))
        return save(fig, path)

    monkeypatch.setattr(plots, 'save', recording)
    return saved


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) [px] from a PNG's IHDR chunk; fails unless ``path`` is a PNG."""
    head = path.read_bytes()[:24]
    assert head[:8] == b'\x89PNG\r\n\x1a\n' and head[12:16] == b'IHDR', f'{path}: not a PNG'
    return int.from_bytes(head[16:20], 'big'), int.from_bytes(head[20:24], 'big')


def assert_drawn(path: Path, fig: Figure) -> None:
    """``path`` is ``fig`` as written: a PNG of the figure's pixel size, with data in every
    panel (a line of at least two finite points on each axes)."""
    width, height = fig.get_size_inches() * fig.dpi
    assert png_size(path) == (round(width), round(height)), path
    for ax in fig.axes:
        points = [np.isfinite(line.get_ydata()).sum() for line in ax.get_lines()]
        assert max(points, default=0) >= 2, f'{path}: nothing drawn in {ax.get_ylabel()!r}'
