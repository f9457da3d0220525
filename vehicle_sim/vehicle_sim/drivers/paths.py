"""Reference paths: straights and arcs joined with continuous heading, projection of a
point onto the path (arc length, lateral error, heading, curvature).

Lateral errors are positive when the point is to the LEFT of the path (seen along the
path direction).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .base import TWO_PI, DriverConfigError


@dataclass
class Projection:
    s: float                # m, arc length of the closest path point
    lateral_error: float    # m, + when the point is left of the path
    heading: float          # rad, path heading there
    curvature: float        # 1/m, + turning left
    x: float                # closest path point
    y: float


class _Segment:
    """A straight (curvature 0) or a constant-radius arc, from a start pose."""

    __slots__ = ("s0", "length", "k", "x0", "y0", "h0", "cx", "cy", "radius")

    def __init__(self, s0, length, curvature, x0, y0, h0):
        self.s0, self.length, self.k = s0, length, curvature
        self.x0, self.y0, self.h0 = x0, y0, h0
        if curvature != 0.0:
            r = 1.0 / curvature                 # signed: + centre on the left
            self.cx = x0 - r * math.sin(h0)
            self.cy = y0 + r * math.cos(h0)
            self.radius = abs(r)

    def pose(self, s):
        """Pose at local arc length s (straight-line extension outside [0, length] for
        straights; arcs continue along the circle)."""
        k = self.k
        if k == 0.0:
            return (self.x0 + s * math.cos(self.h0), self.y0 + s * math.sin(self.h0), self.h0)
        h = self.h0 + k * s
        return (self.cx + math.sin(h) / k, self.cy - math.cos(h) / k, h)

    def end(self):
        return self.pose(self.length)

    def local_candidates(self, px, py, hint):
        """Local arc lengths of the closest point(s) of the infinite line / the circle."""
        if self.k == 0.0:
            return [(px - self.x0) * math.cos(self.h0) + (py - self.y0) * math.sin(self.h0)]
        k = self.k
        # angle of the point seen from the centre, relative to the start point's
        phi0 = math.atan2(self.y0 - self.cy, self.x0 - self.cx)
        phi = math.atan2(py - self.cy, px - self.cx)
        dphi = phi - phi0 if k > 0 else phi0 - phi     # travelled angle, + along the arc
        circumference = TWO_PI * self.radius
        base = (dphi % TWO_PI) * self.radius
        cands = [base + n * circumference for n in range(-1, int(self.length / circumference) + 2)]
        return cands


class Path:
    """A planar reference path of straights and constant-radius arcs.

    ``segments``: list of ``("straight", length)`` or ``("arc", radius, angle)`` with
    ``angle`` in rad, positive = turning left (counter-clockwise). ``start``: (x, y, yaw)
    of the path start. Beyond both ends the path continues straight along the end tangents.
    """

    def __init__(self, segments, start=(0.0, 0.0, 0.0)):
        self._segs: list[_Segment] = []
        x, y, h = (float(v) for v in start)
        s = 0.0
        self.spec = [tuple(seg) for seg in segments]
        for i, seg in enumerate(segments):
            kind = seg[0]
            if kind == "straight":
                length, k = float(seg[1]), 0.0
                if not length > 0.0:
                    raise DriverConfigError(f"path segment {i}: straight length must be > 0, got {seg[1]!r}")
            elif kind == "arc":
                radius, angle = float(seg[1]), float(seg[2])
                if not radius > 0.0 or angle == 0.0 or not math.isfinite(angle):
                    raise DriverConfigError(
                        f"path segment {i}: arc needs radius > 0 and a non-zero angle, got {seg!r}")
                length, k = radius * abs(angle), math.copysign(1.0 / radius, angle)
            else:
                raise DriverConfigError(f"path segment {i}: unknown kind {kind!r} (straight | arc)")
            g = _Segment(s, length, k, x, y, h)
            self._segs.append(g)
            x, y, h = g.end()
            s += length
        if not self._segs:
            raise DriverConfigError("path: at least one segment is needed")
        self.length = s
        self.start = tuple(float(v) for v in start)
        self.end = (x, y, h)

    # ---- constructors
    @classmethod
    def straight(cls, length=1000.0, start=(0.0, 0.0, 0.0)):
        return cls([("straight", length)], start)

    @classmethod
    def entry_arc_exit(cls, radius, angle=TWO_PI, entry=50.0, exit=50.0, start=(0.0, 0.0, 0.0)):
        """Straight entry, constant-radius arc (angle > 0 turns left), straight exit."""
        segs = []
        if entry > 0:
            segs.append(("straight", entry))
        segs.append(("arc", radius, angle))
        if exit > 0:
            segs.append(("straight", exit))
        return cls(segs, start)

    @classmethod
    def iso3888_double_lane_change(cls, offset=3.5, start=(0.0, 0.0, 0.0), approach=50.0,
                                   exit_length=100.0):
        """Centre line of the ISO 3888-1 severe lane change course.

        Sections (m): 1 entry lane 15 (+ ``approach`` before it), 2 lane change 30,
        3 offset lane 25, 4 lane change back 25, 5 exit lane 15 (+ ``exit_length``). The
        centre line shifts left by ``offset`` in sections 2 and back in 4; each change is
        two tangent arcs of equal radius (an S-bend).
        """
        segs = [("straight", approach + 15.0)]
        segs += cls._s_bend(30.0, offset)
        segs.append(("straight", 25.0))
        segs += cls._s_bend(25.0, -offset)
        segs.append(("straight", 15.0 + exit_length))
        return cls(segs, start)

    @staticmethod
    def _s_bend(length, shift):
        """Two tangent arcs that move the line sideways by ``shift`` (+ left) over
        ``length`` of longitudinal distance."""
        theta = 2.0 * math.atan2(abs(shift), length)
        radius = (length / 2.0) / math.sin(theta)
        sign = 1.0 if shift > 0 else -1.0
        return [("arc", radius, sign * theta), ("arc", radius, -sign * theta)]

    # ---- queries
    def pose(self, s):
        """(x, y, heading) at arc length s (straight extensions beyond the ends)."""
        segs = self._segs
        if s <= 0.0:
            g = segs[0]
            if g.k == 0.0:
                return g.pose(s)
            x, y, h = g.pose(0.0)
            return (x + s * math.cos(h), y + s * math.sin(h), h)
        for g in segs:
            if s <= g.s0 + g.length:
                return g.pose(s - g.s0)
        g = segs[-1]
        x, y, h = self.end
        d = s - self.length
        return (x + d * math.cos(h), y + d * math.sin(h), h)

    def curvature(self, s):
        if s < 0.0 or s > self.length:
            return 0.0
        for g in self._segs:
            if s <= g.s0 + g.length:
                return g.k
        return 0.0

    def segment_bounds(self):
        """[(s_start, s_end, curvature), ...] of the segments (m, m, 1/m, + left)."""
        return [(g.s0, g.s0 + g.length, g.k) for g in self._segs]

    def project(self, px, py, s_hint=None, window=30.0) -> Projection:
        """Closest path point to (px, py). With ``s_hint`` (the previous projection) only
        arc lengths within ``window`` m of it are considered, so that a path that crosses
        or overlaps itself (a full circle, several laps) is followed continuously."""
        best = None
        n = len(self._segs)
        for idx, g in enumerate(self._segs):
            lo, hi = 0.0, g.length
            first, last = idx == 0, idx == n - 1
            if s_hint is not None:
                # a segment wholly outside the window has no candidate in it: each lies in
                # [s0, s0 + length] (a straight at a path end extends it outward), and the
                # test below gives each the same verdict (rounding is monotonic)
                end = g.s0 + hi
                if (end < s_hint and abs(end - s_hint) > window and not (last and g.k == 0.0)) or \
                        (g.s0 > s_hint and abs(g.s0 - s_hint) > window and not (first and g.k == 0.0)):
                    continue
            for sl in g.local_candidates(px, py, s_hint):
                # clamp to the segment, except the straight extensions at the path ends
                # (straights at the path ends extend beyond it; everything else is clamped)
                if sl < lo and not (first and g.k == 0.0):
                    sl = lo
                if sl > hi and not (last and g.k == 0.0):
                    sl = hi
                s = g.s0 + sl
                if s_hint is not None and abs(s - s_hint) > window:
                    continue
                x, y, h = self.pose(s)
                d2 = (px - x) ** 2 + (py - y) ** 2
                key = d2 if s_hint is None else (d2, abs(s - s_hint))
                if best is None or key < best[0]:
                    best = (key, s, x, y, h)
        if best is None:                       # hint far from everything: search globally
            return self.project(px, py, None)
        _, s, x, y, h = best
        e = -(px - x) * math.sin(h) + (py - y) * math.cos(h)
        return Projection(s, e, h, self.curvature(s), x, y)
