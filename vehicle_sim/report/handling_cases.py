"""Which report cases are the handling study's: a case name's handling key (vehicle, kind, speed,
load transfer) and the shipped vehicles they run. Speeds in m/s.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence

from vehicle_sim.physics import linear_bicycle
from vehicle_sim.report.case import CaseResult

HANDLING_VEHICLES = {'v1': linear_bicycle.VEHICLE_1, 'v2': linear_bicycle.VEHICLE_2}


def handling_key(name: str) -> tuple[str, str, int, bool] | None:
    """(vehicle 'v1'|'v2', 'step'|'chirp', speed [m/s], load transfer) from a handling name."""
    match = re.fullmatch(r'handling_(v\d+)_(step|chirp)_u(\d+)(_lt)?', name)
    if match is None:
        return None
    return match.group(1), match.group(2), int(match.group(3)), match.group(4) is not None


def shipped_cases(
    results: Sequence[CaseResult], kind: str
) -> Iterator[tuple[CaseResult, tuple[str, str, int, bool]]]:
    """(result, handling key) of every ``kind`` ('step' | 'chirp') case of a shipped vehicle."""
    for res in results:
        key = handling_key(res.name)
        if key is not None and key[1] == kind and key[0] in HANDLING_VEHICLES:
            yield res, key
