"""Reference paths as polylines in the ``odom`` frame (x, y [m]) and their geometry queries.

A :class:`Path` answers where a point is along it (arc length s [m], signed lateral offset [m],
positive to the left of the direction of travel) and which point lies a given arc length ahead.
An open path extends its first and last segment straight on (a straight line needs only two
points); a closed path (a circle) wraps its arc length, lap after lap.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from typing import NamedTuple

# Bounds of a polyline, checked when it is built (so when a scenario loads). |x|, |y| at most
# 1e7 m: ten times the scenario's position fields (1e6 m) and beyond any track, where float64
# still resolves 2e-9 m and the projection's squared distances (< 1e15 m^2) cannot overflow
# (at 1e308 they do, and every tick's steer came out NaN). Segments at least 1 mm long: the
# projection divides by a segment's squared length (1e-200 m squared underflows to 0), and a
# shorter segment has no direction worth steering by.
MAX_COORDINATE_M = 1e7
MIN_SEGMENT_M = 1e-3


class Projection(NamedTuple):
    """The nearest point of a path to a position (odom frame)."""

    segment: int  # index of the nearest segment
    s: float  # arc length of the nearest point [m]
    offset: float  # signed distance to the path, positive left of it [m]


class Path:
    """A polyline through ``points``: at least two, finite, |x| and |y| at most
    ``MAX_COORDINATE_M``, consecutive points at least ``MIN_SEGMENT_M`` apart (ValueError
    naming the point otherwise)."""

    def __init__(self, points: Sequence[tuple[float, float]], *, closed: bool = False) -> None:
        pts = [(float(x), float(y)) for x, y in points]
        for i, (x, y) in enumerate(pts):
            if not (abs(x) <= MAX_COORDINATE_M and abs(y) <= MAX_COORDINATE_M):
                raise ValueError(
                    f'path point {i} = ({x!r}, {y!r}): |x| and |y| must be at most '
                    f'{MAX_COORDINATE_M:g} m'
                )
        if closed:
            pts.append(pts[0])
        if len(pts) < 2:
            raise ValueError('a path needs at least two points')
        self.closed = closed
        self.xs = [p[0] for p in pts]
        self.ys = [p[1] for p in pts]
        self.cum = [0.0]
        for i in range(len(pts) - 1):
            seg = math.hypot(self.xs[i + 1] - self.xs[i], self.ys[i + 1] - self.ys[i])
            if not seg >= MIN_SEGMENT_M:
                j = (i + 1) % (len(pts) - 1) if closed else i + 1
                raise ValueError(
                    f'path points {i} and {j} are {seg:.3g} m apart: segments must be at least '
                    f'{MIN_SEGMENT_M:g} m long'
                )
            self.cum.append(self.cum[-1] + seg)
        self.segments = len(pts) - 1

    @property
    def length(self) -> float:
        """Arc length of the polyline (one lap of a closed path) [m]."""
        return self.cum[-1]

    def _project_segment(self, i: int, px: float, py: float) -> tuple[float, float, float]:
        """(squared distance, arc length, signed offset) of the nearest point of segment i."""
        x0, y0 = self.xs[i], self.ys[i]
        dx, dy = self.xs[i + 1] - x0, self.ys[i + 1] - y0
        seg = self.cum[i + 1] - self.cum[i]
        t = ((px - x0) * dx + (py - y0) * dy) / (seg * seg)
        low = -math.inf if (i == 0 and not self.closed) else 0.0
        high = math.inf if (i == self.segments - 1 and not self.closed) else 1.0
        t = min(max(t, low), high)
        ex, ey = px - (x0 + t * dx), py - (y0 + t * dy)
        offset = (dx * (py - y0) - dy * (px - x0)) / seg
        return ex * ex + ey * ey, self.cum[i] + t * seg, offset

    def project(self, px: float, py: float, hint: int | None = None) -> Projection:
        """The nearest point of the path to (px, py). With ``hint`` (the previous answer's
        segment) the nearest point is searched locally: from the hint's segment on to the next
        and back to the previous one for as long as they come nearer (a few segments per tick
        instead of all of them; paths do not pass near themselves).

        Args:
            px: Point x [m], odom frame.
            py: Point y [m], odom frame.
            hint: The previous answer's segment (None: search all).

        Returns:
            The segment, arc length [m] and signed offset [m]."""
        if hint is None:
            best = min(range(self.segments), key=lambda j: self._project_segment(j, px, py)[0])
        else:
            best = hint
            dist = self._project_segment(best, px, py)[0]
            for direction in (1, -1):
                for _ in range(self.segments):
                    j = best + direction
                    if self.closed:
                        j %= self.segments
                    elif not 0 <= j < self.segments:
                        break
                    d = self._project_segment(j, px, py)[0]
                    if d >= dist:
                        break
                    best, dist = j, d
        _, s, offset = self._project_segment(best, px, py)
        return Projection(best, s, offset)

    def point_at(self, s: float) -> tuple[float, float]:
        """The point at arc length s [m] (wrapped on a closed path, extended on an open one)."""
        if self.closed:
            s = s % self.length
        i = min(max(bisect_right(self.cum, s) - 1, 0), self.segments - 1)
        t = (s - self.cum[i]) / (self.cum[i + 1] - self.cum[i])
        x0, y0 = self.xs[i], self.ys[i]
        return x0 + t * (self.xs[i + 1] - x0), y0 + t * (self.ys[i + 1] - y0)


def straight(heading: float = 0.0, y0: float = 0.0, x0: float = 0.0) -> Path:
    """The straight line through (x0, y0) [m] with ``heading`` [rad] (extended both ways).

    Args:
        heading: Direction [rad] from +x.
        y0: y [m] of the point.
        x0: x [m] of the point.

    Returns:
        The path."""
    c, s = math.cos(heading), math.sin(heading)
    return Path([(x0, y0), (x0 + 100.0 * c, y0 + 100.0 * s)])


def circle(radius: float, spacing: float = 0.5) -> Path:
    """A closed circle of ``radius`` [m] through the origin, tangent to +x there, turning left
    (centre (0, radius)); polyline points ``spacing`` [m] apart at most (chord error
    spacing^2 / (8 radius), 0.3 mm at 100 m)."""
    n = max(8, math.ceil(2.0 * math.pi * radius / spacing))
    pts = []
    for i in range(n):
        phi = 2.0 * math.pi * i / n
        pts.append((radius * math.sin(phi), radius * (1.0 - math.cos(phi))))
    return Path(pts, closed=True)
