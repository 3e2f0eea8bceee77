"""The free angle b of the seed paper: the widest unobstructed angular interval toward a target
segment (normally the goal mouth), with robots as circles. Shooting aims at its centre; the pass
evaluation fields use its width. Compiled with numba because the fields evaluate it at thousands
of points per frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class FreeAngle:
    """The widest open interval [lo, hi] (absolute angles, rad) seen from a point."""

    lo: float
    hi: float

    @property
    def width(self) -> float:
        return self.hi - self.lo

    @property
    def center(self) -> float:
        return 0.5 * (self.lo + self.hi)


@numba.njit(cache=True)
def _widest(px, py, ax, ay, bx, by, fx, fy, obs, radius):
    """(lo, hi) of the widest free interval, relative angles folded back to absolute ones.

    Works in angles relative to the direction to the segment's midpoint, so nothing wraps for a
    point in front of the segment. (fx, fy) is the side the segment is open to (a goal mouth
    faces the field); (0, 0) for both sides. Returns lo == hi when nothing is free.
    """
    mx, my = 0.5 * (ax + bx) - px, 0.5 * (ay + by) - py
    if mx * fx + my * fy >= 0.0 and (fx != 0.0 or fy != 0.0):
        return math.atan2(my, mx), math.atan2(my, mx)  # behind the segment
    ref = math.atan2(my, mx)
    dist_mid = math.hypot(mx, my)
    a0 = math.atan2(ay - py, ax - px) - ref
    a1 = math.atan2(by - py, bx - px) - ref
    a0 = (a0 + math.pi) % (2 * math.pi) - math.pi
    a1 = (a1 + math.pi) % (2 * math.pi) - math.pi
    lo, hi = min(a0, a1), max(a0, a1)
    if hi - lo <= 0.0 or hi - lo >= math.pi:
        return ref, ref  # behind or on the segment's line: nothing to aim at
    n = obs.shape[0]
    starts = np.empty(n)
    ends = np.empty(n)
    k = 0
    for i in range(n):
        ox, oy = obs[i, 0] - px, obs[i, 1] - py
        d = math.hypot(ox, oy)
        r = radius[i]
        if d <= r:
            return ref, ref  # standing inside an obstacle: every direction is blocked
        # Only obstacles in front of the target can block it.
        if ox * mx + oy * my <= 0.0 or d - r > dist_mid + 0.2:
            continue
        c = math.atan2(oy, ox) - ref
        c = (c + math.pi) % (2 * math.pi) - math.pi
        half = math.asin(min(r / d, 1.0))
        starts[k] = c - half
        ends[k] = c + half
        k += 1
    order = np.argsort(starts[:k])
    best_lo, best_hi = lo, lo
    cursor = lo
    for j in range(k):
        s, e = starts[order[j]], ends[order[j]]
        if s > cursor:
            gap_hi = min(s, hi)
            if gap_hi - cursor > best_hi - best_lo:
                best_lo, best_hi = cursor, gap_hi
        cursor = max(cursor, e)
        if cursor >= hi:
            break
    if hi - cursor > best_hi - best_lo:
        best_lo, best_hi = cursor, hi
    if best_hi <= best_lo:
        return ref, ref
    return best_lo + ref, best_hi + ref


@numba.njit(cache=True)
def _widest_many(points, ax, ay, bx, by, fx, fy, obs, radius):
    out = np.empty((points.shape[0], 2))
    for i in range(points.shape[0]):
        lo, hi = _widest(points[i, 0], points[i, 1], ax, ay, bx, by, fx, fy, obs, radius)
        out[i, 0], out[i, 1] = lo, hi
    return out


# The compiled kernel itself, for a caller that already holds float64 contiguous obstacles and
# calls it in a loop (skills/kicking.goal_target's bisection): free_angle without its argument
# conversion. Returns the (lo, hi) of FreeAngle.
widest_interval = _widest


def _obstacles(obstacles, radius) -> tuple[np.ndarray, np.ndarray]:
    obs = np.ascontiguousarray(np.asarray(obstacles, float).reshape(-1, 2))
    rad = np.broadcast_to(np.asarray(radius, float), (len(obs),)).astype(float)
    return obs, np.ascontiguousarray(rad)


def free_angle(point, seg_a, seg_b, obstacles, radius=0.09, facing=(0.0, 0.0)) -> FreeAngle:
    """The widest free interval from `point` toward segment a-b past circular obstacles.

    facing: the direction the segment is open to (e.g. (-1, 0) for the goal at +x); points
    behind it see nothing. (0, 0) for a segment open on both sides.
    """
    obs, rad = _obstacles(obstacles, radius)
    lo, hi = _widest(
        float(point[0]),
        float(point[1]),
        float(seg_a[0]),
        float(seg_a[1]),
        float(seg_b[0]),
        float(seg_b[1]),
        float(facing[0]),
        float(facing[1]),
        obs,
        rad,
    )
    return FreeAngle(lo, hi)


def free_angle_widths(
    points, seg_a, seg_b, obstacles, radius=0.09, facing=(0.0, 0.0)
) -> np.ndarray:
    """(n, 2) [lo, hi] for many points at once (the evaluation fields' inner loop)."""
    obs, rad = _obstacles(obstacles, radius)
    pts = np.ascontiguousarray(np.asarray(points, float).reshape(-1, 2))
    return _widest_many(
        pts,
        float(seg_a[0]),
        float(seg_a[1]),
        float(seg_b[0]),
        float(seg_b[1]),
        float(facing[0]),
        float(facing[1]),
        obs,
        rad,
    )


def aim_point(point, angle: float, seg_a, seg_b) -> np.ndarray:
    """Where a ray from `point` at `angle` meets the line through the segment."""
    p = np.asarray(point, float)
    a, b = np.asarray(seg_a, float), np.asarray(seg_b, float)
    d = np.array([math.cos(angle), math.sin(angle)])
    e = b - a
    denom = d[0] * e[1] - d[1] * e[0]
    if abs(denom) < 1e-12:
        return 0.5 * (a + b)
    t = ((a[0] - p[0]) * e[1] - (a[1] - p[1]) * e[0]) / denom
    return p + t * d
