"""``vehicle-sim dlc-sweep`` on the sweep engine: the ISO 3888-2 entry-speed sweep
(:mod:`vehicle_sim.studies.dlc_sweep`) with each run (vehicle, driver, entry speed) a Dask task,
then each vehicle's and driver's bisection of its highest passing speed one task (a search
whose next speed depends on the last run, so not cases of a sweep SPEC's grid), on the cluster
of :func:`.cluster.ordered_mapper`; the results in the sequential order, so the table, the CSV
and the summary are those of a run in one process.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..studies import dlc_summary, dlc_sweep
from . import cluster


@dataclass(frozen=True)
class DlcSweep:
    """The sweep's runs (vehicle, driver, speed order) and its summary rows (vehicle order)."""

    points: list[dlc_sweep.DlcPoint]
    summary: list[dlc_summary.SummaryRow]


def run_dlc_sweep(
    vehicles: Sequence[str],
    speeds_kmh: Sequence[float],
    scenario: str,
    drivers: Sequence[str],
    *,
    refine: float,
    jobs: int | None = None,
    scheduler: str | None = None,
) -> DlcSweep:
    """The entry-speed sweep and its summary on the sweep engine.

    Args:
        vehicles: Presets or params files.
        speeds_kmh: Entry speeds [km/h].
        scenario: The double lane change scenario (name or file).
        drivers: ``DRIVERS`` entries (:mod:`vehicle_sim.studies.dlc_defaults`).
        refine: Bisection resolution [km/h] (0: the sweep's speeds only).
        jobs: Worker processes of the embedded cluster (None or 0: one per core; 1: in this
            process, no cluster).
        scheduler: A running Dask scheduler's address instead of the embedded cluster.

    Returns:
        The runs and the summary.

    Raises:
        ParameterError: ``jobs`` is negative or the address is none.
        ScenarioError: ``scenario`` is no double lane change.
        ClusterError: The cluster cannot start or the scheduler cannot be reached."""
    dlc_sweep.dlc_base(scenario)  # refused before a cluster starts
    workers = cluster.worker_count(jobs, len(vehicles) * len(drivers) * len(speeds_kmh))
    if scheduler is not None:
        cluster.check_address(scheduler)
    with cluster.ordered_mapper(
        workers=workers, scheduler=scheduler, preload=[dlc_sweep.__name__]
    ) as mapped:
        points = dlc_sweep.dlc_sweep(vehicles, speeds_kmh, scenario, drivers, map_runs=mapped)
        rows = dlc_summary.summary(
            scenario, points, vehicles, drivers, refine=refine, map_runs=mapped
        )
    return DlcSweep(points, rows)
