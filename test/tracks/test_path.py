"""Reference paths: projection (arc length, signed offset), points ahead, closed paths."""

from __future__ import annotations

import math

import pytest

from vehicle_sim.tracks.path import Path, circle, straight


def test_projection_on_a_straight_line_gives_arc_length_and_left_offset() -> None:
    line = straight(heading=0.5, y0=1.0, x0=2.0)
    c, s = math.cos(0.5), math.sin(0.5)
    px, py = 2.0 + 30.0 * c - 1.5 * s, 1.0 + 30.0 * s + 1.5 * c  # 30 m along, 1.5 m left
    near = line.project(px, py)
    assert near.s == pytest.approx(30.0, abs=1e-12)
    assert near.offset == pytest.approx(1.5, abs=1e-12)


def test_an_open_path_extends_its_end_segments() -> None:
    line = straight()
    assert line.project(-50.0, -2.0)[1:] == pytest.approx((-50.0, -2.0))
    assert line.point_at(1000.0) == pytest.approx((1000.0, 0.0))


@pytest.mark.parametrize('phi', [0.0, 1.0, 3.0, 6.0])
def test_a_circle_is_closed_and_wraps_its_arc_length(phi: float) -> None:
    radius = 100.0
    path = circle(radius)
    assert path.length == pytest.approx(2.0 * math.pi * radius, rel=1e-5)
    px, py = (radius + 2.0) * math.sin(phi), radius - (radius + 2.0) * math.cos(phi)
    near = path.project(px, py)
    assert near.s == pytest.approx(radius * phi, abs=0.01)
    assert near.offset == pytest.approx(-2.0, abs=1e-3)  # outside a left turn: right of it
    assert path.point_at(near.s + path.length) == pytest.approx(path.point_at(near.s))


def test_a_local_search_from_a_hint_finds_the_global_nearest_point() -> None:
    path = circle(50.0)
    hint = None
    for i in range(400):  # a lap and a bit, 1 m per call
        phi = i / 50.0
        px, py = 51.0 * math.sin(phi), 50.0 - 51.0 * math.cos(phi)
        near = path.project(px, py, hint)
        assert near == path.project(px, py)
        hint = near.segment


@pytest.mark.parametrize(
    ('points', 'closed', 'message'),
    [
        ([(0.0, 0.0), (0.0, 0.0), (1.0, 0.0)], False, r'points 0 and 1 are 0 m apart'),
        # 1e-200 m squared underflows to 0: the projection divided by it (ZeroDivisionError)
        ([(0.0, 0.0), (1e-200, 0.0)], False, r'points 0 and 1 are 1e-200 m apart: .* 0\.001 m'),
        ([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 5e-4)], True, r'points 3 and 0 are 0\.0005'),
        # finite, but the projection's squares overflow: every steer was NaN
        ([(-1e308, 10.0), (1e308, 10.0)], False, r'point 0 = \(-1e\+308, 10\.0\): .* 1e\+07 m'),
        ([(0.0, 0.0), (1.0, math.inf)], False, r'point 1 = \(1\.0, inf\)'),
        ([(0.0, 0.0), (math.nan, 1.0)], False, r'point 1 = \(nan, 1\.0\)'),
    ],
)
def test_points_out_of_bounds_and_short_segments_are_refused(
    points: list[tuple[float, float]], *, closed: bool, message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        Path(points, closed=closed)


def test_the_bounds_themselves_are_allowed() -> None:
    path = Path([(-1e7, 1e7), (-1e7 + 1e-3, 1e7)])
    assert path.length == pytest.approx(1e-3, rel=1e-6)
