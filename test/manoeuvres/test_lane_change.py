"""Double lane change metrics on synthetic trajectories with known geometry."""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_sim.control.spec import PathSpec
from vehicle_sim.errors import AnalysisError
from vehicle_sim.manoeuvres.lane_change import (
    Body,
    Gate,
    body_corners,
    cones_hit,
    gate_clearance,
    lane_change,
    lateral_extent,
    path_deviation,
    scenario_track,
    scenario_track_path,
    track_gates,
    track_lane_change,
)
from vehicle_sim.scenario import load_scenario
from vehicle_sim.tracks.iso3888 import Iso3888Track
from vehicle_sim.tracks.path import Path

BODY = Body(width=1.8, length=4.5, front=3.5)  # CG 3.5 m behind the front end


def straight(offset: float = 0.0, yaw: float = 0.0) -> dict[str, np.ndarray]:
    t = np.linspace(0.0, 5.0, 501)
    x = 20.0 * t
    n = t.size
    zero = np.zeros(n)
    return {'t': t, 'x': x, 'y': np.full(n, offset), 'yaw': np.full(n, yaw),
            'u': np.full(n, 20.0), 'v': zero, 'r': zero, 'ay': zero}  # fmt: skip


GATES = [Gate(10.0, 25.0, 1.5, -1.5), Gate(40.0, 50.0, 1.5, -1.5)]


def test_straight_line_through_wide_gates_passes() -> None:
    run = straight()
    along_x = Path([(0.0, 0.0), (100.0, 0.0)])
    result = lane_change(**run, body=BODY, gates=GATES, reference=(along_x, 1.0))
    assert result.passed and result.gates_hit == () and result.first_hit_time is None
    assert result.max_path_deviation == pytest.approx(0.0, abs=1e-9)
    assert (result.peak_lateral_acceleration, result.peak_yaw_rate, result.peak_body_slip) == (
        0.0, 0.0, 0.0,
    )  # fmt: skip


def test_offset_line_hits_the_cones_when_its_edge_is_past_them() -> None:
    # Left body edge at 0.7 + 0.9 = 1.6 m > 1.5 m: both gates hit; the front reaches the first
    # gate's start (x = 10 m) when the CG is at 6.5 m, t = 0.325 s.
    result = lane_change(**straight(0.7), body=BODY, gates=GATES)
    assert not result.passed
    assert result.gates_hit == (0, 1)
    assert result.first_hit_time == pytest.approx(0.33, abs=0.011)  # 10 ms samples
    # 0.55 + 0.9 = 1.45 m < 1.5 m: clear.
    assert lane_change(**straight(0.55), body=BODY, gates=GATES).passed


def test_yawed_body_reaches_wider_than_its_width() -> None:
    # At yaw 0.1 rad the front-left corner is 3.5 sin(0.1) + 0.9 cos(0.1) = 1.245 m left of the
    # CG line: inside a 1.3 m half-gate, outside a 1.2 m one.
    x = np.array([0.0])
    corners = body_corners(x, np.zeros(1), np.array([0.1]), BODY)
    assert corners[0, 0, 1] == pytest.approx(3.5 * np.sin(0.1) + 0.9 * np.cos(0.1))
    low, high = lateral_extent(corners, -10.0, 10.0)
    assert high[0] == pytest.approx(3.5 * np.sin(0.1) + 0.9 * np.cos(0.1))
    assert low[0] == pytest.approx(-1.0 * np.sin(0.1) - 0.9 * np.cos(0.1))
    t, y, yaw = np.zeros(1), np.zeros(1), np.array([0.1])
    assert cones_hit(t, x, y, yaw, body=BODY, gates=[Gate(-1, 5, 1.3, -1.3)]) == []
    assert cones_hit(t, x, y, yaw, body=BODY, gates=[Gate(-1, 5, 1.2, -1.3)]) == [(0, 0.0)]


def test_only_the_part_of_the_body_inside_a_section_counts() -> None:
    # Yawed left, the front is wide but only the rear part (x <= 0.5 m) lies in the section:
    # there the body spans the edges clipped at x = 0.5 m.
    corners = body_corners(np.zeros(1), np.zeros(1), np.array([0.1]), BODY)
    low, high = lateral_extent(corners, -5.0, 0.5)
    y_at = np.tan(0.1) * 0.5 + 0.9 / np.cos(0.1)  # the left edge's y at x = 0.5 m
    assert high[0] == pytest.approx(y_at)
    assert np.isnan(lateral_extent(corners, 10.0, 20.0)[0][0])  # not reached


def test_path_deviation_is_the_largest_lateral_offset() -> None:
    x = np.linspace(0.0, 100.0, 1001)
    y = 0.3 * np.sin(x / 10.0)
    along_x = Path([(0.0, 0.0), (100.0, 0.0)])
    assert path_deviation(x, y, np.zeros_like(x), along_x, 1.5) == pytest.approx(0.3, abs=1e-4)
    with pytest.raises(AnalysisError, match='no samples'):
        path_deviation(x[:0], y[:0], x[:0], along_x, 1.5)


@pytest.mark.parametrize('heading', [0.0, 0.28, -1.0])
def test_path_deviation_is_the_rear_axles_normal_distance_from_the_line(heading: float) -> None:
    """A car driving parallel to a line at heading psi, its rear axle d = 0.4 m to the line's
    left: deviation d, the normal distance (|y - y_line(x)| would be d / cos(psi))."""
    rear, d = 1.5, 0.4
    c, s = np.cos(heading), np.sin(heading)
    along = np.linspace(-20.0, 120.0, 141)  # beyond both ends of the line
    x = along * c - d * s + rear * c
    y = along * s + d * c + rear * s
    line = Path([(0.0, 0.0), (100.0 * c, 100.0 * s)])
    assert path_deviation(x, y, np.full_like(x, heading), line, rear) == pytest.approx(d, abs=1e-9)


def test_peaks_and_body_slip() -> None:
    run = straight()
    run['v'] = np.where(run['t'] > 2.0, -2.0, 0.0)
    run['r'] = np.where(run['t'] > 2.0, -0.4, 0.1)
    run['ay'] = np.where(run['t'] > 2.0, 6.0, -7.0)
    result = lane_change(**run, body=BODY, gates=GATES)
    assert result.peak_body_slip == pytest.approx(np.arctan2(2.0, 20.0))
    assert (result.peak_yaw_rate, result.peak_lateral_acceleration) == (0.4, 7.0)


@pytest.mark.parametrize(
    'kwargs', [dict(x_start=5.0, x_end=1.0, y_left=1.0, y_right=-1.0),
               dict(x_start=0.0, x_end=1.0, y_left=-1.0, y_right=1.0)],
)  # fmt: skip
def test_bad_gate(kwargs: dict[str, float]) -> None:
    with pytest.raises(AnalysisError, match='need x_start < x_end'):
        Gate(**kwargs)


@pytest.mark.parametrize('width', [1.8, 2.0, 2.2])
def test_track_gates_follow_table_1_for_the_width(width: float) -> None:
    """ISO 3888-2 Table 1: lane widths 1.1 W + 0.25, W + 1, 1.3 W + 0.25 (>= 3) m; sections 12,
    13.5, 11, 12.5, 12 m; offset lane 1 m left of the entry lane; exit lane on its right line."""
    entry, offset, exit_ = track_gates(Iso3888Track(width, start=30.0))
    assert [(g.x_start, g.x_end) for g in (entry, offset, exit_)] == [
        (30.0, 42.0), (55.5, 66.5), (79.0, 91.0),
    ]  # fmt: skip
    assert entry.y_left - entry.y_right == pytest.approx(1.1 * width + 0.25)
    assert entry.y_left == -entry.y_right  # the entry lane is centred on y = 0
    assert offset.y_left - offset.y_right == pytest.approx(width + 1.0)
    assert offset.y_right - entry.y_left == pytest.approx(1.0)
    assert exit_.y_left - exit_.y_right == pytest.approx(max(1.3 * width + 0.25, 3.0))
    assert exit_.y_right == entry.y_right


def test_gate_clearance_of_a_body_by_a_cone_line() -> None:
    # Body 1.8 m wide at y = 0.3, yaw 0: its left edge at 1.2 m, 0.3 m inside a 1.5 m line.
    corners = body_corners(np.array([0.0, 0.0]), np.array([0.3, 0.7]), np.zeros(2), BODY)
    clearance = gate_clearance(corners, Gate(-10.0, 10.0, 1.5, -1.5))
    assert clearance == pytest.approx([0.3, -0.1])
    assert gate_clearance(corners, Gate(20.0, 30.0, 1.5, -1.5)).tolist() == [np.inf, np.inf]


@pytest.fixture
def dlc_path() -> PathSpec:
    """The shipped double lane change's path: the optimal line through the 1.8 m track."""
    path = scenario_track_path(load_scenario('iso3888_double_lane_change'))
    assert path is not None and dict(path.values)['line'] == 'optimal'
    return path


def run_of(x: np.ndarray, y: np.ndarray, yaw: np.ndarray) -> dict[str, np.ndarray]:
    """Columns of a run along the poses x, y [m], yaw [rad] at 20 m/s, 10 ms samples."""
    zero = np.zeros_like(x)
    t = 0.01 * np.arange(x.size)
    return {'t': t, 'x': x, 'y': y, 'yaw': yaw, 'u': zero + 20.0, 'v': zero, 'r': zero,
            'ay': zero}  # fmt: skip


def test_a_straight_run_through_the_track_hits_only_the_offset_lane(dlc_path: PathSpec) -> None:
    """y = 0 throughout: inside the entry and exit lanes, 3.015 m right of the offset lane's
    right cone line (2.115 m) with its right edge (-0.9 m)."""
    run = straight()  # x = 20 t up to 100 m
    result = track_lane_change(run, dlc_path, front=1.5, rear=1.5)
    assert result.gates_hit == (1,) and not result.passed
    assert result.first_hit_time == pytest.approx((55.5 - 1.5) / 20.0, abs=0.01)
    assert result.clearance == pytest.approx(-0.9 - 2.115)


def test_a_rear_axle_on_the_followed_line_deviates_by_nothing(dlc_path: PathSpec) -> None:
    """The rear axle centre exactly on the optimal line (points 0.1 m apart along it), the CG
    b = 1.5 m ahead along each segment: 0, where the CG runs up to 0.7 m off the centreline."""
    line = dlc_path.build(3.0)  # the exercise car's wheelbase, as its path follower builds it
    s = np.arange(0.0, 170.0, 0.1)  # x from -30 m to past the track
    rear = np.array([line.point_at(v) for v in s])
    ahead = np.array([line.point_at(v + 0.05) for v in s]) - rear
    yaw = np.arctan2(ahead[:, 1], ahead[:, 0])
    x, y = rear[:, 0] + 1.5 * np.cos(yaw), rear[:, 1] + 1.5 * np.sin(yaw)
    result = track_lane_change(run_of(x, y, yaw), dlc_path, front=1.5, rear=1.5)
    assert result.max_path_deviation == pytest.approx(0.0, abs=1e-9)


def test_a_crabbing_car_beside_the_line_deviates_by_its_rear_axles_offset(
    dlc_path: PathSpec,
) -> None:
    """On the straight before the track (y = 0 up to x = 20 m) the rear axle d = 0.3 m left of
    the line, yaw 0.1 rad: deviation d; the CG is d + 1.5 sin(0.1) = 0.45 m off."""
    rear_x = np.linspace(-20.0, 15.0, 351)
    yaw = np.full_like(rear_x, 0.1)
    x, y = rear_x + 1.5 * np.cos(yaw), 0.3 + 1.5 * np.sin(yaw)
    result = track_lane_change(run_of(x, y, yaw), dlc_path, front=1.5, rear=1.5)
    assert result.max_path_deviation == pytest.approx(0.3, abs=1e-9)


def test_scenario_track_is_the_path_followers() -> None:
    track = scenario_track(load_scenario('iso3888_double_lane_change'))
    assert track is not None and (track.width, track.start) == (1.8, 30.0)
    assert scenario_track(load_scenario('iso4138_constant_radius')) is None
