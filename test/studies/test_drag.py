"""Document 002's drag race through the in-process runner."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from vehicle_sim.params import VehicleParams
from vehicle_sim.physics.magic_formula import SURFACES
from vehicle_sim.physics.wheel import AxleInput
from vehicle_sim.scenario import load_scenario
from vehicle_sim.studies import drag, results

SURFACE_KEYS = {'dry': 'dry_asphalt', 'wet': 'wet_asphalt', 'ice': 'ice'}


@pytest.fixture(scope='module')
def drag_table(run: results.Simulate) -> dict[tuple[str, str], float | None]:
    return drag.drag_race_table(run)


@pytest.mark.slow
@pytest.mark.parametrize('key', [(d, s) for d in drag.DRIVES for s in drag.SURFACES])
def test_every_drag_race_passes_100_m(
    run: results.Simulate, drag_table: dict[tuple[str, str], float | None], key: tuple[str, str]
) -> None:
    t100 = drag_table[key]
    result = run(drag.drag_scenario_name(*key))
    assert t100 is not None and 0.0 < t100 < result.scenario.duration
    assert np.all(np.isfinite(result.data))
    x, t = result.column('x'), result.column('t')
    assert float(np.interp(t100, t, x) - x[0]) == pytest.approx(100.0, abs=1e-6)


@pytest.mark.parametrize('drive', drag.DRIVES)
def test_dry_beats_wet_beats_ice(
    drag_table: dict[tuple[str, str], float | None], drive: str
) -> None:
    dry, wet, ice = (drag_table[(drive, s)] for s in drag.SURFACES)
    assert dry is not None and wet is not None and ice is not None
    assert dry < wet < ice


@pytest.mark.parametrize('surface', ['wet', 'ice'])
def test_fwd_beats_rwd_when_grip_limited(
    drag_table: dict[tuple[str, str], float | None], surface: str
) -> None:
    """Document 002's verdict (FWD faster), for this 60/40 car: grip-limited accelerations
    mu g 0.6/(1 + mu h/L) (FWD) and mu g 0.4/(1 - mu h/L) (RWD), h/L = 0.206, favour FWD
    for mu < 0.98, i.e. on wet asphalt and ice."""
    fwd, rwd = drag_table[('fwd', surface)], drag_table[('rwd', surface)]
    assert fwd is not None and rwd is not None
    assert fwd < rwd


def surface_peak(vehicle: VehicleParams, end: str) -> float:
    """Peak pure-longitudinal Fx/Fz [-] of the built tyre over traction slip 0..0.99: a 1e-3
    grid, then a bounded Brent search in the cells either side of the best sample."""
    axle = getattr(vehicle.build(), end)
    fz, vx = 4000.0, 10.0

    def fx(kappa: float) -> float:
        omega = vx / (1.0 - kappa) / axle.radius  # kappa = (omega R - vx) / (omega R)
        return axle.forces(AxleInput(vx, 0.0, fz, 0.0, 0.0, 0.0), omega).fx / fz

    grid = np.linspace(0.0, 0.99, 991)
    best = float(grid[int(np.argmax([fx(k) for k in grid]))])
    found = minimize_scalar(
        lambda k: -fx(k),
        bounds=(max(best - 1e-3, 0.0), min(best + 1e-3, 0.99)),
        method='bounded',
        options={'xatol': 1e-10},
    )
    return -float(found.fun)


@pytest.mark.parametrize('end', ['front', 'rear'])
@pytest.mark.parametrize(('drive', 'surface'), [(d, s) for d in drag.DRIVES for s in SURFACE_KEYS])
def test_surface_override_sets_the_tyre_peak(drive: str, surface: str, end: str) -> None:
    """Document 002 table values reach both tyres; with C > 1 the curve's peak is exactly D, so
    dry 1.0, wet 0.6, ice 0.1 (search tolerance 1e-10 in slip on a flat top: < 1e-9)."""
    vehicle = load_scenario(drag.drag_scenario_name(drive, surface)).load_vehicle()
    table = SURFACES[SURFACE_KEYS[surface]]
    assert getattr(vehicle, f'{end}_tyre').magic_formula.surface == table
    assert surface_peak(vehicle, end) == pytest.approx(table.d, rel=1e-9)
