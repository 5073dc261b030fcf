"""In-process runner: a scenario through the pure step function, no ROS at all."""

from __future__ import annotations

import csv
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scenario_player.scenario import Scenario, load_scenario

from .params import VehicleParams
from .physics.step import COLUMNS, VehicleModel, initial_state, step


@dataclass(frozen=True)
class SimResult:
    """Time series of a run: one row per step, columns as in :data:`COLUMNS` (SI units)."""

    scenario: Scenario
    vehicle: VehicleParams
    data: np.ndarray  # shape (steps + 1, len(COLUMNS))

    def column(self, name: str) -> np.ndarray:
        return self.data[:, COLUMNS.index(name)]

    @property
    def columns(self) -> dict[str, np.ndarray]:
        return {name: self.data[:, i] for i, name in enumerate(COLUMNS)}

    def to_csv(self, path: str | Path) -> None:
        write_csv(path, self.data)


def write_csv(path: str | Path, data: np.ndarray) -> None:
    """Rows as CSV with the :data:`COLUMNS` header; floats written round-trip exact (repr)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open('w', newline='') as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        writer.writerows(data.tolist())


def run(
    scenario: Scenario,
    vehicle: VehicleParams | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> SimResult:
    """Run ``scenario`` (with its own vehicle unless one is given) and return every step."""
    params = vehicle if vehicle is not None else scenario.load_vehicle()
    model: VehicleModel = params.build()
    dt, steps = scenario.dt, scenario.steps
    state = initial_state(
        model,
        scenario.initial_u,
        scenario.initial_v,
        scenario.initial_r,
        scenario.commands(0).steering_angle,
    )
    rows = []
    append = rows.append
    for k, cmd in enumerate(scenario.command_list()):
        state, out = step(model, state, cmd, k * dt, dt)
        append(out)
        if progress is not None and k % 1000 == 0:
            progress(k, steps)
    return SimResult(scenario, params, np.array(rows, dtype=float))


def simulate(name_or_path: str | Path) -> SimResult:
    """Load a scenario by name or path and run it in-process."""
    return run(load_scenario(name_or_path))
