"""The wheelbase and friction coefficient an analysis of a run uses, and where they came from:
given, the run's recorded vehicle, or the default wheelbase. Lengths in m, mu [-].
"""

from __future__ import annotations

from typing import NamedTuple

from vehicle_sim.analysis.defaults import DEFAULT_WHEELBASE_M as DEFAULT_WHEELBASE_M
from vehicle_sim.run_info import RunInfo
from vehicle_sim.vehicle import friction, wheelbase


class Reference(NamedTuple):
    """Wheelbase [m] and mu [-] an analysis uses, and a note on where they came from."""

    wheelbase: float
    mu: float | None
    note: str


def reference(
    info: RunInfo | None, wheelbase_m: float | None = None, mu: float | None = None
) -> Reference:
    """Wheelbase and mu: the given ones, else the stored vehicle's, else the default wheelbase
    (3.0 m, said in the note) and no mu.

    Args:
        info: The run's recorded scenario and vehicle (None: none recorded).
        wheelbase_m: Wheelbase L [m] given by the user, or None.
        mu: Friction coefficient [-] given by the user, or None.

    Returns:
        The wheelbase [m] and mu [-] to use and a note on where they came from."""
    vehicle = info.params() if info is not None else None
    if vehicle is None:
        if wheelbase_m is not None:
            return Reference(wheelbase_m, mu, '')
        note = (
            f'the run records no vehicle: wheelbase L = {DEFAULT_WHEELBASE_M:g} m (the '
            'default) for the neutral-steer reference; give --wheelbase (and --mu)'
        )
        return Reference(DEFAULT_WHEELBASE_M, mu, note)
    length = wheelbase(vehicle) if wheelbase_m is None else wheelbase_m
    mu_used = friction(vehicle) if mu is None else mu
    taken = [f'L = {length:g} m'] if wheelbase_m is None else []
    if mu is None and mu_used is not None:
        taken.append(f'mu = {mu_used:g}')
    note = f'{", ".join(taken)} from the recorded vehicle' if taken else ''
    return Reference(length, mu_used, note)
