"""The smoothest path through a corridor: constructed corridors with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_sim.tracks.corridor import (
    CorridorGate,
    body_bounds,
    peak_curvature,
    smoothest_path,
)

H = 0.25  # [m] grid spacing
HALF = 0.5  # [m] body half width


def grid(x0: float, x1: float) -> np.ndarray:
    return x0 + H * np.arange(round((x1 - x0) / H) + 1)


def test_a_straight_corridor_gives_the_straight_line() -> None:
    x = grid(0.0, 60.0)
    gates = [CorridorGate(5.0, 20.0, -1.0, 1.4), CorridorGate(30.0, 55.0, -0.8, 2.0)]
    y = smoothest_path(x, gates, 2.5, HALF, 0.2)
    assert np.max(np.abs(y - 0.2)) < 1e-9
    assert peak_curvature(x, gates, 2.5, HALF, 0.2) == pytest.approx(0.0, abs=1e-9)


# An offset D over a free stretch L between two lanes that leave the point body (wheelbase 0)
# 1 um of room (1 mm would leave the end headings 0.008 rad free): the path must leave y = 0
# with heading 0 at x = 10 and reach y = D with heading 0 at x = 10 + L.
D, L, START = 2.0, 20.0, 10.0
CLAMPED = [
    CorridorGate(0.0, START, -HALF - 1e-6, HALF + 1e-6),
    CorridorGate(START + L, START + L + 10.0, D - HALF - 1e-6, D + HALF + 1e-6),
]


def test_an_offset_between_clamped_lanes_is_the_cubic() -> None:
    # The least integral of y''^2 with y and y' given at both ends is the cubic
    # D (3 s^2 - 2 s^3), s = (x - START) / L: its peak |y''| is 6 D / L^2 (0.03 1/m).
    x = grid(0.0, START + L + 10.0)
    y = smoothest_path(x, CLAMPED, 0.0, HALF)
    s = np.clip((x - START) / L, 0.0, 1.0)
    assert np.max(np.abs(y - D * (3 * s**2 - 2 * s**3))) < 0.01
    peak = np.max(np.abs(np.diff(y, 2))) / H**2
    assert peak == pytest.approx(6.0 * D / L**2, rel=0.05)  # the grid: O(h / L) = 1.25 %


def test_the_least_peak_curvature_of_an_offset_is_bang_bang() -> None:
    # min max |y''|: +k over the first half, -k over the second, D = k L^2 / 4.
    x = grid(0.0, START + L + 10.0)
    assert peak_curvature(x, CLAMPED, 0.0, HALF) == pytest.approx(4.0 * D / L**2, rel=0.05)


def test_a_curvature_cap_is_kept_and_costs_smoothness() -> None:
    x = grid(0.0, START + L + 10.0)
    cap = 1.05 * 4.0 * D / L**2
    y = smoothest_path(x, CLAMPED, 0.0, HALF, max_curvature=cap)
    assert np.max(np.abs(np.diff(y, 2))) / H**2 <= cap * (1 + 1e-9)


def test_the_body_stays_inside_with_room_to_spare() -> None:
    # With 0.6 m of room in each lane the S is flatter than between clamped lanes and every
    # bound holds (to the solver's rounding).
    x = grid(0.0, START + L + 10.0)
    gates = [CorridorGate(0.0, START, -1.1, 1.1), CorridorGate(START + L, 40.0, D - 1.1, D + 1.1)]
    y = smoothest_path(x, gates, 2.0, HALF)
    a, lo, hi = body_bounds(x, gates, 2.0, HALF)
    assert np.all(a @ y >= lo - 1e-9) and np.all(a @ y <= hi + 1e-9)
    assert np.max(np.abs(np.diff(y, 2))) / H**2 < 6.0 * D / L**2


def test_a_gate_reached_by_the_front_axle_only_bounds_the_path() -> None:
    # Rear axle on x <= 9 m, 2 m wheelbase: only the front reaches the gate from x = 10 m.
    x = grid(0.0, 9.0)
    a, lo, hi = body_bounds(x, [CorridorGate(10.0, 12.0, -1.0, 1.0)], 2.0, HALF)
    assert a.shape[0] > 0
    assert np.all(lo == -0.5) and np.all(hi == 0.5)
    front = a[-1]  # the last segment (8.75 .. 9 m): X = 11 m, 2 m past y_n-1 on its slope
    assert front[-2:] == pytest.approx([1.0 - 9.0, 9.0])


def test_a_corridor_without_a_way_through_is_a_value_error() -> None:
    x = grid(0.0, 20.0)
    gates = [CorridorGate(5.0, 10.0, -1.0, 1.0), CorridorGate(9.0, 15.0, 3.0, 5.0)]
    with pytest.raises(ValueError, match='no path keeps the body inside every gate'):
        smoothest_path(x, gates, 0.0, HALF)
    with pytest.raises(ValueError, match='no path keeps the body inside every gate'):
        peak_curvature(x, gates, 0.0, HALF)


def test_an_uneven_grid_is_a_value_error() -> None:
    with pytest.raises(ValueError, match='uniform increasing grid'):
        smoothest_path(np.array([0.0, 1.0, 2.0, 3.5, 4.0]), [], 0.0, HALF)
