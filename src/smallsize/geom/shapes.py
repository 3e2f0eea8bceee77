"""Segments, circles and axis-aligned rectangles, in metres.

The shapes are frozen dataclasses holding plain floats (so they compare, hash and print well); the
methods take points as arrays of shape (2,) or (..., 2) and broadcast where a caller may want many
points at once (evaluation grids, robot positions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smallsize.geom.angles import normalize_angle

__all__ = ["Circle", "Rect", "Segment"]

Vec = NDArray[np.float64]

# Tolerances for the segment tests. Coordinates are metres on a field a few metres wide, so a
# nanometre per metre of scene is far below anything physical; below a 1e-9 sine the crossing
# point of two lines is too ill-conditioned to be worth computing, so they count as parallel.
_LEN_TOL = 1e-9
_SIN_PARALLEL = 1e-9


def _pair(p: ArrayLike, what: str) -> tuple[float, float]:
    arr = np.asarray(p, dtype=np.float64)
    if arr.shape != (2,):
        raise ValueError(f"{what} must be a 2-vector, got shape {arr.shape}")
    return (float(arr[0]), float(arr[1]))


def _cross(u: Vec, w: Vec) -> float:
    return float(u[0] * w[1] - u[1] * w[0])


@dataclass(frozen=True)
class Segment:
    """The straight segment from `a` to `b` (m)."""

    a: tuple[float, float]
    b: tuple[float, float]

    def __post_init__(self) -> None:
        # Accept arrays or lists, store floats so equality and hashing work.
        object.__setattr__(self, "a", _pair(self.a, "Segment.a"))
        object.__setattr__(self, "b", _pair(self.b, "Segment.b"))

    @property
    def pa(self) -> Vec:
        return np.array(self.a)

    @property
    def pb(self) -> Vec:
        return np.array(self.b)

    @property
    def length(self) -> float:
        return math.hypot(self.b[0] - self.a[0], self.b[1] - self.a[1])

    @property
    def midpoint(self) -> Vec:
        return (self.pa + self.pb) / 2.0

    def closest_point(self, p: ArrayLike) -> Vec:
        """The point of the segment nearest to each point `p` (shape (2,) or (..., 2))."""
        pts = np.asarray(p, dtype=np.float64)
        a, d = self.pa, self.pb - self.pa
        dd = float(d @ d)
        if dd == 0.0:  # degenerate segment: every query lands on its single point
            return np.broadcast_to(a, pts.shape).copy()
        t = np.clip(((pts - a) @ d) / dd, 0.0, 1.0)
        return a + t[..., np.newaxis] * d

    def distance(self, p: ArrayLike) -> float | Vec:
        """Distance from each point `p` to the segment."""
        pts = np.asarray(p, dtype=np.float64)
        diff = pts - self.closest_point(pts)
        return np.hypot(diff[..., 0], diff[..., 1])

    def intersection(self, other: Segment) -> Vec | None:
        """A common point of the two segments, or None when they do not meet.

        Crossing segments give their crossing point. Collinear overlapping segments give the
        overlap's end nearest to `self.a`, so `intersects` and `intersection` always agree.
        """
        p, r = self.pa, self.pb - self.pa
        q, s = other.pa, other.pb - other.pa
        # Length tolerance relative to the coordinates' size: a nanometre on a field-sized scene.
        scale = max(float(np.abs(np.concatenate([p, q, self.pb, other.pb])).max()), 1.0)
        tol = _LEN_TOL * scale
        lr, ls = math.hypot(*r), math.hypot(*s)
        qp = q - p
        if lr <= tol and ls <= tol:  # two points
            return p.copy() if math.hypot(*qp) <= 2.0 * tol else None
        if lr <= tol:  # self is a point
            return p.copy() if other.distance(p) <= tol else None
        if ls <= tol:  # other is a point
            return q.copy() if self.distance(q) <= tol else None
        denom = _cross(r, s)
        if abs(denom) > _SIN_PARALLEL * lr * ls:
            t = _cross(qp, s) / denom
            u = _cross(qp, r) / denom
            if -tol / lr <= t <= 1.0 + tol / lr and -tol / ls <= u <= 1.0 + tol / ls:
                return p + min(max(t, 0.0), 1.0) * r
            return None
        # Parallel: they meet only if collinear (q on self's line) and overlapping.
        if abs(_cross(qp, r)) / lr > tol:
            return None
        rr = lr * lr
        t0 = float(qp @ r) / rr
        t1 = float((other.pb - p) @ r) / rr
        lo, hi = max(min(t0, t1), 0.0), min(max(t0, t1), 1.0)
        if lo > hi + tol / lr:
            return None
        return p + min(lo, 1.0) * r

    def intersects(self, other: Segment) -> bool:
        """True if the segments share at least one point (touching counts)."""
        return self.intersection(other) is not None


@dataclass(frozen=True)
class Circle:
    """A disc of `radius` (m) around `center`: robots and the ball as obstacles."""

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _pair(self.center, "Circle.center"))
        r = float(self.radius)
        if not (r >= 0.0 and math.isfinite(r)):
            raise ValueError(f"Circle.radius must be finite and >= 0, got {self.radius}")
        object.__setattr__(self, "radius", r)

    @property
    def pc(self) -> Vec:
        return np.array(self.center)

    def contains(self, p: ArrayLike, margin: float = 0.0) -> bool | NDArray[np.bool_]:
        """True where `p` is within radius + margin of the centre (boundary included)."""
        d = np.asarray(p, dtype=np.float64) - self.pc
        return np.hypot(d[..., 0], d[..., 1]) <= self.radius + margin

    def distance(self, p: ArrayLike) -> float | Vec:
        """Distance from `p` to the disc: 0 inside, else distance to the circle."""
        d = np.asarray(p, dtype=np.float64) - self.pc
        return np.maximum(np.hypot(d[..., 0], d[..., 1]) - self.radius, 0.0)

    def intersects_segment(self, seg: Segment) -> bool:
        """True if the segment touches or enters the disc (a path blocked by an obstacle)."""
        return bool(seg.distance(self.pc) <= self.radius)

    def segment_intersections(self, seg: Segment) -> list[Vec]:
        """Points where the segment crosses the circle line, ordered from `seg.a` (0, 1 or 2)."""
        a, d = seg.pa, seg.pb - seg.pa
        f = a - self.pc
        qa = float(d @ d)
        if qa == 0.0:
            on = abs(math.hypot(*f) - self.radius) <= 1e-12 * max(self.radius, 1.0)
            return [a.copy()] if on else []
        qb = 2.0 * float(f @ d)
        qc = float(f @ f) - self.radius * self.radius
        disc = qb * qb - 4.0 * qa * qc
        if disc < 0.0:
            return []
        root = math.sqrt(disc)
        ts = sorted({(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)})
        return [a + t * d for t in ts if 0.0 <= t <= 1.0]

    def subtended_half_angle(self, p: ArrayLike) -> float | Vec:
        """Half the angle the disc covers as seen from `p`: asin(r / d); pi from inside.

        Inside the disc every direction is blocked, hence pi (the whole circle of directions).
        """
        d = np.asarray(p, dtype=np.float64) - self.pc
        dist = np.hypot(d[..., 0], d[..., 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            half = np.arcsin(np.clip(self.radius / dist, 0.0, 1.0))
        return np.where(dist < self.radius, np.pi, half)

    def tangent_angles(self, p: ArrayLike) -> tuple[float, float] | None:
        """Directions (rad) of the two tangent rays from `p`, as (start, end) counter-clockwise.

        The disc shadows the directions from `start` counter-clockwise to `end` (this interval
        may wrap through pi). None when `p` is inside the disc, where no tangent exists.
        """
        px, py = _pair(p, "p")
        dx, dy = self.center[0] - px, self.center[1] - py
        dist = math.hypot(dx, dy)
        if dist < self.radius or dist == 0.0:
            return None
        toward = math.atan2(dy, dx)
        half = math.asin(min(self.radius / dist, 1.0))
        return (normalize_angle(toward - half), normalize_angle(toward + half))


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle: the field, the defense areas, the goals."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    def __post_init__(self) -> None:
        vals = [float(v) for v in (self.x_min, self.x_max, self.y_min, self.y_max)]
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"Rect bounds must be finite, got {vals}")
        if vals[0] > vals[1] or vals[2] > vals[3]:
            raise ValueError(f"Rect needs x_min <= x_max and y_min <= y_max, got {vals}")
        for name, v in zip(("x_min", "x_max", "y_min", "y_max"), vals, strict=True):
            object.__setattr__(self, name, v)

    @property
    def width(self) -> float:
        """Extent along x."""
        return self.x_max - self.x_min

    @property
    def height(self) -> float:
        """Extent along y."""
        return self.y_max - self.y_min

    @property
    def center(self) -> Vec:
        return np.array([(self.x_min + self.x_max) / 2.0, (self.y_min + self.y_max) / 2.0])

    @property
    def corners(self) -> Vec:
        """The four corners, counter-clockwise from (x_min, y_min); shape (4, 2)."""
        return np.array(
            [
                [self.x_min, self.y_min],
                [self.x_max, self.y_min],
                [self.x_max, self.y_max],
                [self.x_min, self.y_max],
            ]
        )

    def expanded(self, margin: float) -> Rect:
        """The rectangle grown by `margin` on every side (negative shrinks; may not invert)."""
        return Rect(
            self.x_min - margin, self.x_max + margin, self.y_min - margin, self.y_max + margin
        )

    def contains(self, p: ArrayLike, margin: float = 0.0) -> bool | NDArray[np.bool_]:
        """True where `p` lies in the rectangle grown by `margin` (boundary included)."""
        pts = np.asarray(p, dtype=np.float64)
        x, y = pts[..., 0], pts[..., 1]
        return (
            (x >= self.x_min - margin)
            & (x <= self.x_max + margin)
            & (y >= self.y_min - margin)
            & (y <= self.y_max + margin)
        )

    def clamp(self, p: ArrayLike) -> Vec:
        """The nearest point inside the rectangle (points inside are unchanged)."""
        pts = np.asarray(p, dtype=np.float64)
        return np.stack(
            [
                np.clip(pts[..., 0], self.x_min, self.x_max),
                np.clip(pts[..., 1], self.y_min, self.y_max),
            ],
            axis=-1,
        )

    def distance(self, p: ArrayLike) -> float | Vec:
        """Distance from `p` to the rectangle: 0 inside or on the boundary."""
        pts = np.asarray(p, dtype=np.float64)
        d = pts - self.clamp(pts)
        return np.hypot(d[..., 0], d[..., 1])

    def project_outside(self, p: ArrayLike, margin: float = 0.0) -> Vec:
        """Move points inside the rectangle grown by `margin` to its nearest boundary point.

        Points already on or outside that boundary come back unchanged. Used to push a target out
        of a defense area (with the robot radius as margin). Ties go to x_min, x_max, y_min, y_max
        in that order.
        """
        pts = np.asarray(p, dtype=np.float64)
        r = self.expanded(margin) if margin else self
        x, y = pts[..., 0], pts[..., 1]
        gaps = np.stack([x - r.x_min, r.x_max - x, y - r.y_min, r.y_max - y], axis=-1)
        side = np.argmin(gaps, axis=-1)
        inside = np.all(gaps > 0.0, axis=-1)
        nx = np.where(side == 0, r.x_min, np.where(side == 1, r.x_max, x))
        ny = np.where(side == 2, r.y_min, np.where(side == 3, r.y_max, y))
        out = np.stack([np.where(inside, nx, x), np.where(inside, ny, y)], axis=-1)
        return out

    def intersects_segment(self, seg: Segment) -> bool:
        """True if the segment touches the rectangle (Liang-Barsky clipping)."""
        (x0, y0), (x1, y1) = seg.a, seg.b
        dx, dy = x1 - x0, y1 - y0
        t0, t1 = 0.0, 1.0
        for pk, qk in (
            (-dx, x0 - self.x_min),
            (dx, self.x_max - x0),
            (-dy, y0 - self.y_min),
            (dy, self.y_max - y0),
        ):
            if pk == 0.0:
                if qk < 0.0:
                    return False  # parallel to this side and outside it
                continue
            t = qk / pk
            if pk < 0.0:
                t0 = max(t0, t)
            else:
                t1 = min(t1, t)
            if t0 > t1:
                return False
        return True
