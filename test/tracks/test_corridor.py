"""The smoothest path through a corridor: constructed corridors with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_sim.tracks.corridor import (
    CorridorGate,
    NoseIn,
    body_bounds,
    nose_in_rows,
    one_blas_thread,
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


# What the lanes' 1 um of room leaves free: y within 1 um and the end headings within
# THETA = 2 um / H = 8e-6 rad.
THETA = 2e-6 / H


def test_an_offset_between_clamped_lanes_is_the_cubic() -> None:
    # The least integral of y''^2 with y and y' given at both ends is the cubic
    # D (3 s^2 - 2 s^3), s = (x - START) / L: its peak |y''| is 6 D / L^2 (0.03 1/m). On the
    # grid, the least sum of squared second differences with y = 0 up to node 0 and y = D from
    # node N = L / H on is the cubic in the node index through (-1, 0), (0, 0), (N, D),
    # (N + 1, D): its peak second difference is 3.6 % below 6 D / L^2 (O(h / L)).
    x = grid(0.0, START + L + 10.0)
    y = smoothest_path(x, CLAMPED, 0.0, HALF)
    n = round(L / H)
    cubic = np.poly1d(np.polyfit([-1, 0, n, n + 1], [0.0, 0.0, D, D], 3))
    i = np.round((x - START) / H)
    expected = np.where(i <= 0, 0.0, np.where(i >= n, D, cubic(i)))
    peak, expected_peak = (np.max(np.abs(np.diff(v, 2))) / H**2 for v in (y, expected))
    assert expected_peak == pytest.approx(6.0 * D / L**2 * (1 - 0.0364), rel=1e-3)
    # The room moves each end heading by THETA at most: the Hermite cubic by (4/27) L THETA
    # per end (2.4e-5 m; measured 1.6e-5 m for both) and its peak |y''| by (4 + 2) THETA / L
    # (8.3e-5 of it; measured 8.1e-5).
    assert np.max(np.abs(y - expected)) < 1e-6 + 2 * 4 / 27 * L * THETA
    assert peak == pytest.approx(expected_peak, rel=6 * THETA / L / expected_peak)


def test_the_least_peak_curvature_of_an_offset_is_bang_bang() -> None:
    # min max |y''|: +k over the first half, -k over the second, D = k L^2 / 4. On the grid:
    # second differences +k h^2 at nodes 0 .. N/2 - 1, 0 at N/2, -k h^2 after, sum to
    # D = k h^2 N (N + 2) / 4, so k = 4 D / (L (L + 2 H)), 2.4 % below 4 D / L^2. The room's
    # end headings (THETA each) carry the path THETA L / 2 closer: k by THETA L / D less
    # (8e-5; measured 8.1e-5 with the 1 um of offset).
    x = grid(0.0, START + L + 10.0)
    k = 4.0 * D / (L * (L + 2 * H))
    assert peak_curvature(x, CLAMPED, 0.0, HALF) == pytest.approx(
        k, rel=THETA * L / D + 2e-6 / D + 1e-6
    )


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


def test_a_constant_nose_in_narrows_the_lane_by_its_lever_times_the_angle() -> None:
    """Nose-in alpha0 on every row: a body point d ahead of the rear axle (d = X - x_{i+1},
    at most the wheelbase L) loses d alpha0 of room on each side; the front axle L alpha0."""
    x, wheelbase, alpha0 = grid(0.0, 30.0), 2.0, 0.05
    gate = CorridorGate(0.0, 20.0, -1.0, 1.0)
    a, b = nose_in_rows(x, [gate], wheelbase, HALF, NoseIn((alpha0,), (0.0,)))
    left, right = a[0::2], a[1::2]
    assert np.array_equal(left, -right)  # the same point, both sides
    lever = (gate.left - HALF - b[0::2]) / alpha0
    assert lever.max() == pytest.approx(wheelbase, rel=1e-12)
    assert np.allclose(gate.left - HALF - b[0::2], -(gate.right + HALF) - b[1::2])
    expected = sorted(
        min(x[i + 1] + wheelbase, gate.end) - x[i + 1]
        for i in range(x.size - 1)
        if x[i] <= gate.end and min(x[i + 1] + wheelbase, gate.end) > x[i + 1]
    )
    assert sorted(lever[lever > 1e-9]) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize(('room', 'fits'), [(0.49, True), (0.51, False)])
def test_a_body_whose_front_swings_past_the_spare_width_fits_no_lane(
    room: float, *, fits: bool
) -> None:
    """A lane 0.5 m wider than the body on each side: a nose-in alpha0 with L alpha0 = 0.49 m
    leaves the straight line, 0.51 m leaves nothing (the front corners would leave the lane)."""
    x, wheelbase = grid(0.0, 30.0), 2.0
    gates = [CorridorGate(5.0, 20.0, -1.0, 1.0)]
    slip = NoseIn((room / wheelbase,), (0.0,))
    if fits:
        assert peak_curvature(x, gates, wheelbase, HALF, nose_in=slip) == pytest.approx(
            0.0, abs=1e-9
        )
        y = smoothest_path(x, gates, wheelbase, HALF, nose_in=slip)
        assert np.max(np.abs(y)) < 1e-9
    else:
        with pytest.raises(ValueError, match='no path'):
            peak_curvature(x, gates, wheelbase, HALF, nose_in=slip)


def test_no_nose_in_at_any_curvature_is_the_plain_corridor() -> None:
    """Lines that are 0 at kappa = 0 and negative beyond (alpha = 0): the same least peak
    curvature and the same path as without body slip."""
    x = grid(-5.0, 45.0)
    gates = [CorridorGate(0.0, 10.0, -1.0, 1.0), CorridorGate(25.0, 35.0, 1.5, 3.5)]
    zero = NoseIn((0.0, -0.01), (0.0, 0.0))
    plain = peak_curvature(x, gates, 2.5, HALF)
    assert peak_curvature(x, gates, 2.5, HALF, nose_in=zero) == pytest.approx(plain, rel=1e-9)
    assert np.allclose(
        smoothest_path(x, gates, 2.5, HALF, nose_in=zero),
        smoothest_path(x, gates, 2.5, HALF),
        atol=1e-9,
    )


def test_a_nose_in_growing_with_curvature_asks_for_a_longer_bend() -> None:
    """The same lane offset with the body turned 20 rad per 1/m of curvature into the bend (0.1
    rad at the plain peak): the front corners need room, so the least peak curvature rises."""
    x = grid(-5.0, 45.0)
    gates = [CorridorGate(0.0, 10.0, -1.0, 1.0), CorridorGate(25.0, 35.0, 1.5, 3.5)]
    plain = peak_curvature(x, gates, 2.5, HALF)
    assert peak_curvature(x, gates, 2.5, HALF, nose_in=NoseIn((0.0,), (20.0,))) > 1.05 * plain


def test_the_solvers_run_on_one_thread_of_numpy_s_and_scipy_s_blas() -> None:
    """Within one_blas_thread every loaded BLAS (numpy's OpenBLAS and scipy's, its own copy)
    runs on one thread, and the setting is restored after."""
    import scipy.linalg  # loads scipy's BLAS beside numpy's
    from threadpoolctl import threadpool_info

    def blas() -> list[dict[str, object]]:
        return [i for i in threadpool_info() if i['user_api'] == 'blas']

    before = {str(i['filepath']): i['num_threads'] for i in blas()}
    assert scipy.linalg is not None and len(before) >= 2  # numpy's and scipy's libraries
    with one_blas_thread():
        assert {str(i['filepath']): i['num_threads'] for i in blas()} == dict.fromkeys(before, 1)
    assert {str(i['filepath']): i['num_threads'] for i in blas()} == before
