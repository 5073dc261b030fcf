"""ISO 3888-2 track geometry (Table 1), its centreline and its optimal line."""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_sim.manoeuvres.lane_change import Body, body_corners, gate_clearance, track_gates
from vehicle_sim.tracks.iso3888 import LINE_MARGIN_M, Iso3888Track
from vehicle_sim.tracks.path import Path


def test_lanes_for_a_1_8_m_car() -> None:
    track = Iso3888Track(1.8, start=30.0)
    entry, offset, exit_ = track.lanes
    assert (entry.start, entry.end) == (30.0, 42.0)
    assert (offset.start, offset.end) == (55.5, 66.5)
    assert (exit_.start, exit_.end) == (79.0, 91.0)
    assert track.end - track.start == 61.0  # the standard's total length
    assert entry.left - entry.right == pytest.approx(1.1 * 1.8 + 0.25)
    assert offset.left - offset.right == pytest.approx(1.8 + 1.0)
    assert offset.right - entry.left == pytest.approx(1.0)
    assert exit_.left - exit_.right == pytest.approx(3.0)  # 1.3 W + 0.25 = 2.59 < 3 m
    assert exit_.right == entry.right


def test_a_wide_car_gets_the_wider_exit_lane() -> None:
    exit_ = Iso3888Track(2.5).lanes[2]
    assert exit_.left - exit_.right == pytest.approx(1.3 * 2.5 + 0.25)


def test_the_centreline_runs_through_every_lane_centre() -> None:
    track = Iso3888Track(1.8)
    line = track.centreline()
    for lane in track.lanes:
        for x in (lane.start, 0.5 * (lane.start + lane.end), lane.end):
            near = line.project(x, lane.centre)
            assert near.offset == pytest.approx(0.0, abs=1e-12)


def heading(line: Path) -> np.ndarray:
    return np.arctan2(np.diff(line.ys), np.diff(line.xs))


def curvature(line: Path) -> np.ndarray:
    """Heading change per arc length [1/m] at each inner point of the polyline."""
    ds = 0.5 * np.hypot(np.diff(line.xs), np.diff(line.ys))
    return np.diff(heading(line)) / (ds[:-1] + ds[1:])


# The sweep's vehicles: lanes' design width W and wheelbase a + b [m].
VEHICLES = [(1.8, 3.0), (2.0, 3.2), (2.2, 2.6)]


@pytest.mark.parametrize(('width', 'wheelbase'), VEHICLES)
def test_the_optimal_line_keeps_the_body_inside_every_lane(width: float, wheelbase: float) -> None:
    # Checked with the analysis' own geometry (the yawed axle rectangle against the cone
    # lines), the body placed on every path point with the path's heading: inside by the
    # margin, less the small-angle error: the body's sides at x are half / cos(psi) from its
    # centre line, not half (0.037 to 0.058 m at the line's steepest, 0.28 to 0.32 rad; where
    # it is steepest the body is between the lanes: the clearance is 0.082 to 0.085 m).
    track = Iso3888Track(width, start=30.0)
    line = track.optimal_line(wheelbase)
    yaw = heading(line)
    x_rear, y_rear = np.array(line.xs[:-1]), np.array(line.ys[:-1])
    x, y = x_rear + 0.5 * wheelbase * np.cos(yaw), y_rear + 0.5 * wheelbase * np.sin(yaw)
    corners = body_corners(x, y, yaw, Body(width, wheelbase, 0.5 * wheelbase))
    clearance = min(np.min(gate_clearance(corners, g)) for g in track_gates(track))
    slant = 0.5 * width * (1.0 / np.cos(np.max(np.abs(yaw))) - 1.0)
    assert clearance > LINE_MARGIN_M - slant - 1e-9


@pytest.mark.parametrize(('width', 'wheelbase'), VEHICLES)
def test_the_optimal_line_turns_smoothly_and_less_than_the_centreline(
    width: float, wheelbase: float
) -> None:
    track = Iso3888Track(width, start=30.0)
    line, centre = track.optimal_line(wheelbase), track.centreline()
    kappa = curvature(line)
    assert np.max(np.abs(np.diff(heading(line)))) < 0.25 * 0.05  # no kink: h x 0.05 1/m
    assert np.max(np.abs(kappa)) < 0.6 * np.max(np.abs(curvature(centre)))
    assert heading(line)[0] == heading(line)[-1] == 0.0  # straight on at both ends
    assert line.ys[0] == track.lanes[0].centre


def test_the_optimal_line_is_the_same_floats_every_time() -> None:
    first, second = (
        Iso3888Track(1.8, 30.0).optimal_line(3.0),
        Iso3888Track(1.8, 30.0).optimal_line(3.0),
    )
    assert (first.xs, first.ys) == (second.xs, second.ys)


def test_a_wider_margin_costs_curvature() -> None:
    track = Iso3888Track(1.8, start=30.0)
    tight, wide = track.optimal_line(3.0, margin=0.0), track.optimal_line(3.0, margin=0.2)
    assert np.max(np.abs(curvature(tight))) < np.max(np.abs(curvature(wide)))


def test_line_picks_the_reference() -> None:
    track = Iso3888Track(1.8, start=30.0)
    assert track.line('centreline', 3.0).ys == track.centreline().ys
    assert track.line('optimal', 3.0).ys == track.optimal_line(3.0).ys
