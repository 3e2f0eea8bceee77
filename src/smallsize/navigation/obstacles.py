"""Obstacles in configuration space, and the compiled collision queries the planner runs on them.

Every obstacle here is already grown by the moving robot's radius (and its margins), so the robot
is a point: a path is free when its segments miss every obstacle. There are three primitives,
which cover everything the world and the rules put in the way:

- discs (x, y, r): other robots (and the chain of discs that covers a moving robot's predicted
  sweep), the ball, the ball keep-out circle, the centre circle, the ends of a placement stadium;
- boxes (centre, unit axis u, half-lengths along u and v = perp(u)): goals, defense areas, the
  body of a placement stadium (any orientation);
- keep-in half-planes n . p <= c: the field boundary, one's own half before a kick-off, the line
  behind the ball at a penalty.

All queries are exact for these shapes (no sampling along segments) and take whole arrays of
segments or points at once; their loops are numba kernels (cache=True: NumPy spent ~35 us per
query on call overhead, for a few microseconds of arithmetic), and `ray_t` is also called
directly by the planner's own kernels. A segment that starts inside an obstacle may leave it:
that obstacle does not block it when the segment heads out (its direction within ~66 degrees of
the way out, cos > `escape_cos`, as CMDragons' ERRT allowed), so a robot that finds itself inside
a zone (pushed in, or a zone that appeared around it) can always get out.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["ESCAPE_COS", "ObstacleSet", "ray_t"]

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
_RING_REACH = float(_RING_RADII[-1])
# Times the ring may double when nothing within it is free (a point far outside the keep-in
# region, or deep on the wrong side of the penalty line): 3 m * 2^11, beyond any field.
_RING_GROWTH = 12
_FREE_EPS = 1e-4  # m, how far beyond a boundary a projected point is placed
_PULL = np.linspace(0.0, 1.0, 33)  # fractions of the way to a ring point, nearest_free's pull-back


@numba.njit(cache=True)
def ray_t(ax, ay, bx, by, m, circles, boxes, planes, esc):
    """The fraction of segment a->b travelled before it first touches an obstacle that the
    mask row m (len(obstacles),) switches on: `ObstacleSet.ray_cast` for one segment, compiled
    (the planner's kernels call it directly).

    Exact for discs (the quadratic's entry root), boxes (slab clipping in the box's frame) and
    half-planes (the exit parameter); a segment that starts inside an obstacle is not blocked by
    it while it heads out (cos > esc with the way out).
    """
    C, R, H = circles.shape[0], boxes.shape[0], planes.shape[0]
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy + 1e-18
    sdd = math.sqrt(dd)
    best = math.inf
    for i in range(C):
        if not m[i]:
            continue
        px, py, r = circles[i, 0], circles[i, 1], circles[i, 2]
        ex, ey = ax - px, ay - py
        s = -(ex * dx + ey * dy)  # (p - a).d
        c0 = ex * ex + ey * ey - r * r  # < 0 inside
        disc = s * s - dd * c0
        if disc < 0.0:
            continue  # the line misses the circle
        sq = math.sqrt(disc)
        if s + sq <= 0.0:
            continue  # the circle lies behind the origin
        if c0 < 0.0 and -s > esc * math.sqrt(max(c0 + r * r, 0.0) * dd):
            continue  # leaving the disc it starts in
        t = max(s - sq, 0.0) / dd
        if t < best:
            best = t
    for j in range(R):
        if not m[C + j]:
            continue
        cx, cy, ux, uy = boxes[j, 0], boxes[j, 1], boxes[j, 2], boxes[j, 3]
        hu, hv = boxes[j, 4], boxes[j, 5]
        ex, ey = ax - cx, ay - cy
        au = ex * ux + ey * uy  # the origin in the box's frame (v = perp(u))
        av = -ex * uy + ey * ux
        du = dx * ux + dy * uy
        dv = -dx * uy + dy * ux
        if du == 0.0:
            du = 1e-300  # parallel to a side: the slab is all or nothing
        if dv == 0.0:
            dv = 1e-300
        t1, t2 = (-hu - au) / du, (hu - au) / du
        lo_u, hi_u = min(t1, t2), max(t1, t2)
        t1, t2 = (-hv - av) / dv, (hv - av) / dv
        lo_v, hi_v = min(t1, t2), max(t1, t2)
        enter = max(lo_u, lo_v)
        leave = min(hi_u, hi_v)
        if enter > leave or leave < 0.0:
            continue
        if enter < 0.0 and leave > 0.0:
            # Inside: the way out is the nearest face's outward normal.
            if hu - abs(au) <= hv - abs(av):
                out_dir = math.copysign(1.0, au) * du if au != 0.0 else 0.0
            else:
                out_dir = math.copysign(1.0, av) * dv if av != 0.0 else 0.0
            if out_dir > esc * sdd:
                continue
        t = max(enter, 0.0)
        if t < best:
            best = t
    for h in range(H):
        if not m[C + R + h]:
            continue
        nx, ny = planes[h, 0], planes[h, 1]
        slack = planes[h, 2] - (nx * ax + ny * ay)  # >= 0 on the allowed side
        nd = nx * dx + ny * dy  # > 0 heads for the boundary
        if slack < -1e-9:
            if -nd > esc * sdd:
                continue  # outside, heading back in
            t = 0.0
        else:
            # The exit parameter slack / nd as a rate, so that no division meets a zero.
            rate = nd / max(slack, 1e-12)
            t = 1.0 / max(rate, 1e-300)
        if t < best:
            best = t
    return best


@numba.njit(cache=True)
def _ray_cast_kernel(a, b, masks, rows, circles, boxes, planes, esc, out):
    """out[k]: `ray_t` of segment k, masked by masks[rows[k]]."""
    for k in range(a.shape[0]):
        out[k] = ray_t(
            a[k, 0], a[k, 1], b[k, 0], b[k, 1], masks[rows[k]], circles, boxes, planes, esc
        )


@numba.njit(cache=True)
def _point_free(x, y, m, circles, boxes, planes):
    """Point (x, y) is outside every obstacle that mask row m switches on (boundaries free)."""
    C, R = circles.shape[0], boxes.shape[0]
    for i in range(C):
        if m[i]:
            dx, dy, r = x - circles[i, 0], y - circles[i, 1], circles[i, 2]
            if dx * dx + dy * dy - r * r < -1e-12:
                return False
    for j in range(R):
        if m[C + j]:
            ex, ey, ux, uy = x - boxes[j, 0], y - boxes[j, 1], boxes[j, 2], boxes[j, 3]
            if (
                abs(ex * ux + ey * uy) < boxes[j, 4] - 1e-9
                and abs(-ex * uy + ey * ux) < boxes[j, 5] - 1e-9
            ):
                return False
    for h in range(planes.shape[0]):
        if m[C + R + h] and planes[h, 2] - (planes[h, 0] * x + planes[h, 1] * y) < -1e-9:
            return False
    return True


@numba.njit(cache=True)
def _points_free_kernel(p, masks, rows, circles, boxes, planes, out):
    for k in range(p.shape[0]):
        out[k] = _point_free(p[k, 0], p[k, 1], masks[rows[k]], circles, boxes, planes)


@numba.njit(cache=True)
def _closer(x, y, px, py, best, bx, by, m, circles, boxes, planes):
    """(best, bx, by) updated with candidate (x, y) when it is free and nearer to p."""
    d2 = (x - px) ** 2 + (y - py) ** 2
    if d2 < best and _point_free(x, y, m, circles, boxes, planes):
        return d2, x, y
    return best, bx, by


@numba.njit(cache=True)
def _along_line(px, py, qx, qy, tx, ty, m, circles, boxes, planes, clearance, best, bx, by):
    """`_closer` over the points of the line q + s t (t a unit vector) where it leaves each
    obstacle (grown by clearance): the ends of every free stretch of the line are among them, so
    the nearest free point of the line to p is found exactly (p's foot on the line is q)."""
    C, R, H = circles.shape[0], boxes.shape[0], planes.shape[0]
    for i in range(C):
        if not m[i]:
            continue
        wx, wy = circles[i, 0] - qx, circles[i, 1] - qy
        sc = wx * tx + wy * ty  # the centre's foot on the line
        dn = -wx * ty + wy * tx  # the centre's distance from it
        r = circles[i, 2] + clearance
        if dn * dn < r * r:
            h = math.sqrt(r * r - dn * dn)
            for s in (sc - h, sc + h):
                best, bx, by = _closer(
                    qx + s * tx, qy + s * ty, px, py, best, bx, by, m, circles, boxes, planes
                )
    for j in range(R):
        if not m[C + j]:
            continue
        cx, cy, ux, uy = boxes[j, 0], boxes[j, 1], boxes[j, 2], boxes[j, 3]
        hu, hv = boxes[j, 4] + clearance, boxes[j, 5] + clearance
        au, av = (qx - cx) * ux + (qy - cy) * uy, -(qx - cx) * uy + (qy - cy) * ux
        du, dv = tx * ux + ty * uy, -tx * uy + ty * ux
        lo, hi = -math.inf, math.inf  # the line's stretch inside the box (slab clipping)
        for a, d, half in ((au, du, hu), (av, dv, hv)):
            if abs(d) < 1e-12:
                if abs(a) >= half:
                    lo, hi = math.inf, -math.inf  # parallel to the slab, outside it
            else:
                t1, t2 = (-half - a) / d, (half - a) / d
                lo, hi = max(lo, min(t1, t2)), min(hi, max(t1, t2))
        if lo < hi:
            for s in (lo, hi):
                best, bx, by = _closer(
                    qx + s * tx, qy + s * ty, px, py, best, bx, by, m, circles, boxes, planes
                )
    for g in range(H):
        if not m[C + R + g]:
            continue
        nd = planes[g, 0] * tx + planes[g, 1] * ty
        if abs(nd) > 1e-12:  # where the line crosses this half-plane's (inset) boundary
            s = (planes[g, 2] - clearance - planes[g, 0] * qx - planes[g, 1] * qy) / nd
            best, bx, by = _closer(
                qx + s * tx, qy + s * ty, px, py, best, bx, by, m, circles, boxes, planes
            )
    return best, bx, by


@numba.njit(cache=True)
def _nearest_free_kernel(px, py, m, circles, boxes, planes, clearance, ring, pull):
    """`ObstacleSet.nearest_free` for one point under mask row m: (x, y).

    Candidates in order (the first nearest free one wins): the projections onto each
    containing disc, onto each containing box's four sides, past each half-plane and along the
    line just past each half-plane that p is outside (`_along_line`: the way across may be
    blocked right at the projection, by a robot behind the penalty line), and past all of them
    at once, for a corner; else p itself if free; else the nearest free ring point, the ring
    scaled up until it reaches past every obstacle (p may lie far out), pulled back toward p
    along `pull` (fractions from 0 to 1) as far as it stays free.
    """
    C, R, H = circles.shape[0], boxes.shape[0], planes.shape[0]
    best, bx, by = math.inf, px, py
    have = False  # any candidate at all (free or not)
    reach = 0.0  # how far the masked discs and boxes extend from p, or p lies past a plane
    for i in range(C):
        if not m[i]:
            continue
        cx, cy, r = circles[i, 0], circles[i, 1], circles[i, 2]
        dx, dy = px - cx, py - cy
        reach = max(reach, math.hypot(dx, dy) + r)
        if dx * dx + dy * dy - r * r < 0.0:
            have = True
            n = math.hypot(dx, dy)
            ux, uy = (dx / n, dy / n) if n > 1e-9 else (1.0, 0.0)
            x, y = cx + ux * (r + clearance), cy + uy * (r + clearance)
            best, bx, by = _closer(x, y, px, py, best, bx, by, m, circles, boxes, planes)
    # Each containing box's sides: +u for all boxes, then -u, +v, -v (v = perp(u)).
    for side in range(4):
        for j in range(R):
            if not m[C + j]:
                continue
            cx, cy, ux, uy = boxes[j, 0], boxes[j, 1], boxes[j, 2], boxes[j, 3]
            du = (px - cx) * ux + (py - cy) * uy
            dv = -(px - cx) * uy + (py - cy) * ux
            if side == 0:
                reach = max(reach, math.hypot(du, dv) + boxes[j, 4] + boxes[j, 5])
            if not (abs(du) < boxes[j, 4] and abs(dv) < boxes[j, 5]):
                continue
            have = True
            hu, hv = boxes[j, 4] + clearance, boxes[j, 5] + clearance
            if side < 2:  # on the line through p along u
                s = hu if side == 0 else -hu
                x, y = cx - dv * uy + s * ux, cy + dv * ux + s * uy
            else:  # on the line through p along v
                s = hv if side == 2 else -hv
                x, y = cx + du * ux - s * uy, cy + du * uy + s * ux
            best, bx, by = _closer(x, y, px, py, best, bx, by, m, circles, boxes, planes)
    outside = False
    for h in range(H):
        if m[C + R + h] and planes[h, 0] * px + planes[h, 1] * py - planes[h, 2] > 0.0:
            outside = True
    if outside:
        have = True
        sx, sy = 0.0, 0.0
        for h in range(H):
            over = planes[h, 0] * px + planes[h, 1] * py - planes[h, 2] if m[C + R + h] else 0.0
            reach = max(reach, over)
            over = max(over, 0.0)
            x, y = px - (over + clearance) * planes[h, 0], py - (over + clearance) * planes[h, 1]
            best, bx, by = _closer(x, y, px, py, best, bx, by, m, circles, boxes, planes)
            if over > 0.0:
                best, bx, by = _along_line(
                    px, py, x, y, -planes[h, 1], planes[h, 0],
                    m, circles, boxes, planes, clearance, best, bx, by,
                )  # fmt: skip
            sx += (over + _FREE_EPS) * planes[h, 0]
            sy += (over + _FREE_EPS) * planes[h, 1]
        best, bx, by = _closer(px - sx, py - sy, px, py, best, bx, by, m, circles, boxes, planes)
    if have and best < math.inf:
        return bx, by
    if _point_free(px, py, m, circles, boxes, planes):
        return px, py
    # Rings out to 3 m, then twice as far each time until they reach past every disc and box.
    scale = 1.0
    for _ in range(_RING_GROWTH):
        for k in range(ring.shape[0]):
            x, y = px + scale * ring[k, 0], py + scale * ring[k, 1]
            best, bx, by = _closer(x, y, px, py, best, bx, by, m, circles, boxes, planes)
        if best < math.inf or scale * _RING_REACH > reach:
            break
        scale *= 2.0
    if best == math.inf:
        return px, py  # a world that is all obstacle
    # Pull back toward p along the line: the ring is coarse.
    for f in pull:
        x, y = px + f * (bx - px), py + f * (by - py)
        if _point_free(x, y, m, circles, boxes, planes):
            return x, y
    return px, py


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
        "_R",
        "_all",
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
        # Contiguous float64: what the compiled ray cast takes without copying.
        self.circles = np.ascontiguousarray(self.circles.reshape(-1, 3))
        self.boxes = np.ascontiguousarray(self.boxes.reshape(-1, 6))
        self.halfplanes = np.ascontiguousarray(self.halfplanes.reshape(-1, 3))
        self.bounds = tuple(float(v) for v in bounds)
        self.labels = tuple(labels)
        self.escape_cos = float(escape_cos)
        C, R, H = len(self.circles), len(self.boxes), len(self.halfplanes)
        self._R = R
        self._all = np.ones((1, C + R + H), dtype=np.bool_)  # the mask row of "no mask"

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
        p = np.ascontiguousarray(p, dtype=np.float64).reshape(-1, 2)
        if mask is None:
            masks, rows = self._all, np.zeros(len(p), dtype=np.int64)
        else:
            masks = np.ascontiguousarray(mask, dtype=np.bool_).reshape(len(p), len(self))
            rows = np.arange(len(p), dtype=np.int64)
        out = np.empty(len(p), dtype=np.bool_)
        _points_free_kernel(p, masks, rows, self.circles, self.boxes, self.halfplanes, out)
        return out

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
        (exact when one obstacle holds p), and for each half-plane p is outside, the nearest free
        point of the line just inside it (the projection may be blocked: a robot standing behind
        the penalty line); if none of them is free (overlapping obstacles), rings of points
        around p, out to 3 m and then doubling until they reach past every disc and box, and the
        nearest free one is pulled back toward p as far as it stays free. Returns p unchanged
        when no candidate is free (a world that is all obstacle), so the caller always gets a
        point. mask: optional (len(self),) bool, which
        obstacles count. clearance: how far beyond the boundary a projected point is placed (a
        goal right on a boundary can only be approached from outside; a little room helps).
        """
        p = np.asarray(p, dtype=np.float64).reshape(2)
        m = self._all[0] if mask is None else np.ascontiguousarray(mask, dtype=np.bool_)
        x, y = _nearest_free_kernel(
            float(p[0]),
            float(p[1]),
            m.reshape(len(self)),
            self.circles,
            self.boxes,
            self.halfplanes,
            float(clearance),
            _RING,
            _PULL,
        )
        return np.array([x, y])

    # ----- segments -----------------------------------------------------------------------

    def ray_cast(self, a: Array, b: Array, mask: Array | None = None) -> Array:
        """(B,) the fraction of each segment a->b travelled before it first touches an obstacle.

        a, b: (B, 2) float arrays. mask: optional (B, len(self)) bool, which obstacles count for
        each segment (the navigator checks several robots' segments against one team-wide set).
        A value >= 1 (up to inf) means the whole segment is free; 0 means blocked at the start
        (inside an obstacle that it does not leave). The distance to the first contact is
        t * |b - a|.
        """
        a = np.asarray(a, dtype=np.float64).reshape(-1, 2)
        b = np.asarray(b, dtype=np.float64).reshape(-1, 2)
        if mask is None:
            return self.ray_cast_rows(a, b, self._all, np.zeros(len(a), dtype=np.int64))
        mask = np.asarray(mask, dtype=np.bool_).reshape(len(a), len(self))
        return self.ray_cast_rows(a, b, mask, np.arange(len(a), dtype=np.int64))

    def ray_cast_rows(self, a: Array, b: Array, masks: Array, rows: Array) -> Array:
        """`ray_cast` with segment k masked by masks[rows[k]]: the planner's hot loop.

        masks: (n, len(self)) bool, one row per robot; rows: (B,) int64. Sharing the robots'
        rows spares building a (B, len(self)) mask for every query. a, b: (B, 2) float64.
        """
        out = np.empty(len(a))
        _ray_cast_kernel(
            np.ascontiguousarray(a, dtype=np.float64),
            np.ascontiguousarray(b, dtype=np.float64),
            np.ascontiguousarray(masks, dtype=np.bool_),
            np.ascontiguousarray(rows, dtype=np.int64),
            self.circles,
            self.boxes,
            self.halfplanes,
            self.escape_cos,
            out,
        )
        return out

    def segments_free(self, a: Array, b: Array) -> Array:
        """(B,) True where the segment a->b (rows of (B, 2)) touches no obstacle."""
        return self.ray_cast(a, b) >= 1.0

    def segment_free(self, a: Array, b: Array) -> bool:
        return bool(self.ray_cast(np.asarray(a, float), np.asarray(b, float))[0] >= 1.0)
