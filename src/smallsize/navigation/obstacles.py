"""Obstacles in configuration space, and the vectorized collision queries the planner runs on them.

Every obstacle here is already grown by the moving robot's radius (and its margins), so the robot
is a point: a path is free when its segments miss every obstacle. There are three primitives,
which cover everything the world and the rules put in the way:

- discs (x, y, r): other robots (and the chain of discs that covers a moving robot's predicted
  sweep), the ball, the ball keep-out circle, the centre circle, the ends of a placement stadium;
- boxes (centre, unit axis u, half-lengths along u and v = perp(u)): goals, defense areas, the
  body of a placement stadium (any orientation);
- keep-in half-planes n . p <= c: the field boundary, one's own half before a kick-off, the line
  behind the ball at a penalty.

All queries are exact for these shapes (no sampling along segments) and work on whole arrays of
segments at once with a handful of NumPy operations, whatever the number of obstacles: the planner
checks a batch of extensions in one call. A segment that starts inside an obstacle may leave it:
that obstacle does not block it when the segment heads out (its direction within ~66 degrees of
the way out, cos > `escape_cos`, as CMDragons' ERRT allowed), so a robot that finds itself inside
a zone (pushed in, or a zone that appeared around it) can always get out.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["ESCAPE_COS", "ObstacleSet"]

Array = np.ndarray

# A segment starting inside an obstacle may leave it when its direction is within acos(0.4) = 66
# degrees of the way out (CMDragons' ERRT: the dot product with the repulsion vector > 0.40).
ESCAPE_COS = 0.4

_EMPTY3 = np.zeros((0, 3))
_EMPTY6 = np.zeros((0, 6))

# Candidate directions and distances for `nearest_free` when projecting onto the containing
# obstacles' boundaries is not enough (overlapping obstacles): rings around the point.
_RING_ANGLES = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
_RING_RADII = np.array([0.03, 0.06, 0.1, 0.15, 0.22, 0.3, 0.4, 0.55, 0.75, 1.0, 1.4, 2.0, 3.0])
_RING = (
    _RING_RADII[:, None, None]
    * np.stack([np.cos(_RING_ANGLES), np.sin(_RING_ANGLES)], axis=-1)[None, :, :]
).reshape(-1, 2)
_FREE_EPS = 1e-4  # m, how far beyond a boundary a projected point is placed


def box_from_rect(x_min: float, x_max: float, y_min: float, y_max: float, grow: float = 0.0):
    """An axis-aligned rectangle (grown by `grow` on every side) as a box row."""
    return (
        0.5 * (x_min + x_max),
        0.5 * (y_min + y_max),
        1.0,
        0.0,
        0.5 * (x_max - x_min) + grow,
        0.5 * (y_max - y_min) + grow,
    )


def stadium(a: Array, b: Array, radius: float) -> tuple[Array, Array]:
    """The set within `radius` of segment ab, as (2 discs (2,3), 1 box (1,6))."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    d = b - a
    length = math.hypot(d[0], d[1])
    u = d / length if length > 1e-9 else np.array([1.0, 0.0])
    mid = 0.5 * (a + b)
    discs = np.array([[a[0], a[1], radius], [b[0], b[1], radius]])
    box = np.array([[mid[0], mid[1], u[0], u[1], 0.5 * length, radius]])
    return discs, box


class ObstacleSet:
    """Discs, boxes and keep-in half-planes for one robot in one frame (already grown).

    circles: (C, 3) rows x, y, r. boxes: (R, 6) rows cx, cy, ux, uy, hu, hv (u a unit vector,
    hu/hv half-lengths along u and perp(u)). halfplanes: (H, 3) rows nx, ny, c: allowed where
    nx*x + ny*y <= c (n a unit vector). bounds: (x_min, x_max, y_min, y_max), where the planner
    draws random states (the keep-in region's bounding box). labels: one name per obstacle, in the
    order circles, boxes, halfplanes (for debug annotations; may be empty).
    """

    __slots__ = (
        "circles",
        "boxes",
        "halfplanes",
        "bounds",
        "labels",
        "escape_cos",
        "_r2",
        "_h",
        "_R",
        "_c",
        "_Xa",
        "_Xd",
        "_k",
    )

    def __init__(
        self,
        circles: Array | None = None,
        boxes: Array | None = None,
        halfplanes: Array | None = None,
        bounds: tuple[float, float, float, float] = (-1e3, 1e3, -1e3, 1e3),
        labels: tuple[str, ...] = (),
        escape_cos: float = ESCAPE_COS,
    ) -> None:
        self.circles = _EMPTY3 if circles is None else np.asarray(circles, dtype=np.float64)
        self.boxes = _EMPTY6 if boxes is None else np.asarray(boxes, dtype=np.float64)
        self.halfplanes = _EMPTY3 if halfplanes is None else np.asarray(halfplanes, np.float64)
        self.circles = self.circles.reshape(-1, 3)
        self.boxes = self.boxes.reshape(-1, 6)
        self.halfplanes = self.halfplanes.reshape(-1, 3)
        self.bounds = tuple(float(v) for v in bounds)
        self.labels = tuple(labels)
        self.escape_cos = float(escape_cos)
        c, b, h = self.circles, self.boxes, self.halfplanes
        C, R, H = len(c), len(b), len(h)
        self._R = R
        self._r2 = c[:, 2] * c[:, 2]
        self._h = np.concatenate([b[:, 4], b[:, 5]])  # (2R,) half-lengths along u, then v
        self._c = h[:, 2]
        # What a segment query multiplies by, for all obstacles in one matrix product each:
        # d @ Xd gives d.p (discs), d's coordinates along each box's u and v = perp(u) (boxes),
        # n.d (half-planes); a @ Xa + k gives |a - p|^2 - r^2 - |a|^2 (discs), a's coordinates
        # in each box's frame (boxes) and c - n.a (half-planes).
        Xd = np.empty((2, C + 2 * R + H))
        Xd[:, :C] = c[:, :2].T
        Xd[0, C : C + R] = b[:, 2]
        Xd[1, C : C + R] = b[:, 3]
        Xd[0, C + R : C + 2 * R] = -b[:, 3]
        Xd[1, C + R : C + 2 * R] = b[:, 2]
        Xd[:, C + 2 * R :] = h[:, :2].T
        Xa = Xd.copy()
        Xa[:, :C] *= -2.0
        Xa[:, C + 2 * R :] *= -1.0
        k = np.empty(C + 2 * R + H)
        k[:C] = c[:, 0] * c[:, 0] + c[:, 1] * c[:, 1] - self._r2
        k[C : C + R] = -(b[:, 0] * b[:, 2] + b[:, 1] * b[:, 3])
        k[C + R : C + 2 * R] = b[:, 0] * b[:, 3] - b[:, 1] * b[:, 2]
        k[C + 2 * R :] = self._c
        self._Xa, self._Xd, self._k = Xa, Xd, k

    def __len__(self) -> int:
        return len(self.circles) + len(self.boxes) + len(self.halfplanes)

    def __repr__(self) -> str:
        return (
            f"ObstacleSet({len(self.circles)} discs, {len(self.boxes)} boxes, "
            f"{len(self.halfplanes)} half-planes)"
        )

    # ----- points -------------------------------------------------------------------------

    def points_free(self, p: Array, mask: Array | None = None) -> Array:
        """(P,) True where the point (rows of (P, 2)) is outside every obstacle.

        Boundaries count as free, so a point placed on a boundary by `nearest_free` is usable.
        mask: optional (P, len(self)) bool, which obstacles count for each point.
        """
        p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
        g = p @ self._Xa + self._k
        C, R = len(self._r2), self._R
        parts = []
        if C:
            parts.append(g[:, :C] + (p[:, 0] * p[:, 0] + p[:, 1] * p[:, 1])[:, None] < -1e-12)
        if R:
            inside = np.abs(g[:, C : C + 2 * R]) < self._h - 1e-9
            parts.append(inside[:, :R] & inside[:, R:])
        if len(self._c):
            parts.append(g[:, C + 2 * R :] < -1e-9)
        if not parts:
            return np.ones(len(p), dtype=bool)
        hit = parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)
        if mask is not None:
            hit &= mask
        return ~hit.any(axis=1)

    def subset(self, keep: Array) -> ObstacleSet:
        """The obstacles where keep (len(self),) is True, as a set of their own."""
        keep = np.asarray(keep, dtype=bool)
        C, R = len(self.circles), self._R
        labels = (
            tuple(x for x, k in zip(self.labels, keep, strict=False) if k) if self.labels else ()
        )
        return ObstacleSet(
            self.circles[keep[:C]],
            self.boxes[keep[C : C + R]],
            self.halfplanes[keep[C + R :]],
            bounds=self.bounds,
            labels=labels,
            escape_cos=self.escape_cos,
        )

    def point_free(self, p: Array) -> bool:
        return bool(self.points_free(p)[0])

    def containing(self, p: Array) -> list[str]:
        """Labels of the obstacles that contain point p (for debug; unnamed ones as 'kind#i')."""
        p = np.asarray(p, dtype=np.float64).reshape(2)
        out = []
        names = list(self.labels) + [""] * (len(self) - len(self.labels))
        for i, (x, y, r) in enumerate(self.circles):
            if (p[0] - x) ** 2 + (p[1] - y) ** 2 < r * r - 1e-12:
                out.append(names[i] or f"disc#{i}")
        nc = len(self.circles)
        for j in range(self._R):
            cx, cy, ux, uy, hu, hv = self.boxes[j]
            du, dv = (p[0] - cx) * ux + (p[1] - cy) * uy, -(p[0] - cx) * uy + (p[1] - cy) * ux
            if abs(du) < hu - 1e-9 and abs(dv) < hv - 1e-9:
                out.append(names[nc + j] or f"box#{j}")
        nb = nc + self._R
        for k, (nx, ny, c) in enumerate(self.halfplanes):
            if nx * p[0] + ny * p[1] > c + 1e-9:
                out.append(names[nb + k] or f"halfplane#{k}")
        return out

    def nearest_free(
        self, p: Array, mask: Array | None = None, clearance: float = _FREE_EPS
    ) -> Array:
        """The free point nearest to p: p itself when free.

        First candidates are p's projections onto the boundary of each obstacle that contains it
        (exact when one obstacle holds p); if none of them is free (overlapping obstacles), rings
        of points around p out to 3 m, and the nearest free one is pulled back toward p as far as
        it stays free. Returns p unchanged when no candidate is free (a world that is all
        obstacle), so the caller always gets a point. mask: optional (len(self),) bool, which
        obstacles count. clearance: how far beyond the boundary a projected point is placed (a
        goal right on a boundary can only be approached from outside; a little room helps).
        """
        p = np.asarray(p, dtype=np.float64).reshape(2)
        g = p @ self._Xa + self._k
        C, R = len(self._r2), self._R
        if mask is not None:
            mask = np.asarray(mask, dtype=bool)
            mc, mb, mh = mask[:C], mask[C : C + R], mask[C + R :]
        else:
            mc = mb = mh = True

        def free(pts):
            m = None if mask is None else np.broadcast_to(mask, (len(pts), len(mask)))
            return self.points_free(pts, m)

        cands = []
        if C:
            inside = (g[:C] + (p[0] * p[0] + p[1] * p[1]) < 0.0) & mc
            if inside.any():
                c = self.circles[inside]
                d = p - c[:, :2]
                n = np.hypot(d[:, 0], d[:, 1])
                ok = n > 1e-9
                dirs = np.where(ok[:, None], d / np.where(ok, n, 1.0)[:, None], [1.0, 0.0])
                cands.append(c[:, :2] + dirs * (c[:, 2:3] + clearance))
        if R:
            w = g[C : C + 2 * R]
            inside = (np.abs(w[:R]) < self._h[:R]) & (np.abs(w[R:]) < self._h[R:]) & mb
            if inside.any():
                b = self.boxes[inside]
                u, v = b[:, 2:4], np.stack([-b[:, 3], b[:, 2]], axis=1)
                du, dv = w[:R][inside], w[R:][inside]
                hu, hv = b[:, 4:5] + clearance, b[:, 5:6] + clearance
                cu = b[:, :2] + dv[:, None] * v
                cv = b[:, :2] + du[:, None] * u
                cands += [cu + hu * u, cu - hu * u, cv + hv * v, cv - hv * v]
        if len(self._c):
            over = np.where(mh, -g[C + 2 * R :], 0.0)
            if (over > 0.0).any():
                h = self.halfplanes
                cands.append(p - (np.maximum(over, 0.0) + clearance)[:, None] * h[:, :2])
                # Outside two half-planes at once (a corner): both projections together.
                cands.append(
                    p - ((np.maximum(over, 0.0) + _FREE_EPS)[:, None] * h[:, :2]).sum(0)[None]
                )
        if cands:
            pts = np.concatenate(cands)
            ok = free(pts)
            if ok.any():
                pts = pts[ok]
                d2 = ((pts - p) ** 2).sum(axis=1)
                return pts[int(np.argmin(d2))].copy()
        if free(p[None])[0]:
            return p.copy()
        pts = p + _RING
        ok = free(pts)
        if not ok.any():
            return p.copy()
        pts = pts[ok]
        d2 = ((pts - p) ** 2).sum(axis=1)
        best = pts[int(np.argmin(d2))]
        # Pull back toward p along the line: the ring is coarse.
        fr = np.linspace(0.0, 1.0, 33)[:, None]
        line = p + fr * (best - p)
        ok = free(line)
        return line[int(np.argmax(ok))].copy()

    # ----- segments -----------------------------------------------------------------------

    def ray_cast(self, a: Array, b: Array, mask: Array | None = None) -> Array:
        """(B,) the fraction of each segment a->b travelled before it first touches an obstacle.

        a, b: (B, 2) float arrays. mask: optional (B, len(self)) bool, which obstacles count for
        each segment (the navigator checks several robots' segments against one team-wide set).
        A value >= 1 (up to inf) means the whole segment is free; 0 means blocked at the start
        (inside an obstacle that it does not leave). The distance to the first contact is
        t * |b - a|. This is the planner's hot loop: two small matrix products cover
        every obstacle, then a few element-wise operations per primitive kind.
        """
        if a.ndim == 1:
            a = a.reshape(1, 2)
        if b.ndim == 1:
            b = b.reshape(1, 2)
        d = b - a
        ax, ay, dx, dy = a[:, 0], a[:, 1], d[:, 0], d[:, 1]
        dd = (dx * dx + dy * dy + 1e-18)[:, None]
        g0 = a @ self._Xa + self._k  # (B, M): origins against every obstacle (see __init__)
        g1 = d @ self._Xd  # (B, M): directions against every obstacle
        C, R, H = len(self._r2), self._R, len(self._c)
        esc = self.escape_cos
        ts = []
        if C:
            s = g1[:, :C] - (ax * dx + ay * dy)[:, None]  # (p - a).d
            c0 = g0[:, :C] + (ax * ax + ay * ay)[:, None]  # |a - p|^2 - r^2: < 0 inside
            disc = s * s - dd * c0  # >= 0: the line meets the circle
            sq = np.sqrt(np.maximum(disc, 0.0))
            tc = np.maximum(s - sq, 0.0) / dd  # entry parameter; 0 from inside
            tc[(disc < 0.0) | (s + sq <= 0.0)] = np.inf  # misses, or lies behind the origin
            inside = c0 < 0.0
            if inside.any():
                # Leaving is allowed: the direction points away from the centre (cos > escape).
                leaving = inside & (-s > esc * np.sqrt(np.maximum(c0 + self._r2, 0.0) * dd))
                tc[leaving] = np.inf
            ts.append(tc)
        if R:
            aw = g0[:, C : C + 2 * R]  # origins in each box's frame: u columns, then v columns
            dw = g1[:, C : C + 2 * R]
            dw[dw == 0.0] = 1e-300  # parallel to a side: the slab is all or nothing
            t1 = (-self._h - aw) / dw
            t2 = (self._h - aw) / dw
            lo = np.minimum(t1, t2)
            hi = np.maximum(t1, t2)
            enter = np.maximum(lo[:, :R], lo[:, R:])
            leave = np.minimum(hi[:, :R], hi[:, R:])
            tb = np.maximum(enter, 0.0)
            tb[(enter > leave) | (leave < 0.0)] = np.inf
            inside = (enter < 0.0) & (leave > 0.0)
            if inside.any():
                # The way out is the nearest face's outward normal.
                gap = self._h - np.abs(aw)
                out = np.where(
                    gap[:, :R] <= gap[:, R:],
                    np.sign(aw[:, :R]) * dw[:, :R],
                    np.sign(aw[:, R:]) * dw[:, R:],
                )
                tb[inside & (out > esc * np.sqrt(dd))] = np.inf
            ts.append(tb)
        if H:
            slack = g0[:, C + 2 * R :]  # c - n.a: >= 0 on the allowed side
            nd = g1[:, C + 2 * R :]  # n.d: > 0 heads for the boundary
            # Exit parameter slack / nd as a rate, so that no division meets a zero.
            rate = nd / np.maximum(slack, 1e-12)
            th = 1.0 / np.maximum(rate, 1e-300)
            outside = slack < -1e-9
            if outside.any():
                th[outside] = 0.0
                th[outside & (-nd > esc * np.sqrt(dd))] = np.inf
            ts.append(th)
        if not ts:
            return np.full(len(a), np.inf)
        t_all = ts[0] if len(ts) == 1 else np.concatenate(ts, axis=1)
        if mask is not None:
            t_all[~mask] = np.inf
        return t_all.min(axis=1)

    def segments_free(self, a: Array, b: Array) -> Array:
        """(B,) True where the segment a->b (rows of (B, 2)) touches no obstacle."""
        return self.ray_cast(a, b) >= 1.0

    def segment_free(self, a: Array, b: Array) -> bool:
        return bool(self.ray_cast(np.asarray(a, float), np.asarray(b, float))[0] >= 1.0)
