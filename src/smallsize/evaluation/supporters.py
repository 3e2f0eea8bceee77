"""Several supporters on one pass field (seed paper IV-B, "Properties").

The pass field (pass_fields.py) does not depend on which robot receives, so a frame evaluates
it once for every kind. Each supporter then takes its own view of it:

- reachable in time (hard 0/1): the robot gets from where it is to p, from rest, before the
  pass arrives there, allowing the passer `prep_time` to get ready;
- discounted where the others are: the paper's "each robot's evaluation discounts the areas
  occupied by the others". The field is multiplied by a ramp that is 0 within `discount_inner`
  of another supporter's point and 1 beyond `discount_outer`. Supporters are taken in robot-id
  order; the ones already planned this frame count at their new points, the rest at the points
  they kept from the last frame (or where they stand);
- kept with hysteresis: a supporter moves to a new best only when it beats the value of its
  kept point in this frame's field by `hysteresis` (relative) plus `hysteresis_abs`, so noise
  does not make it jitter and two supporters do not swap. Best spots often lie right at the
  edge of a blocked lane or shot, where a centimetre of noise flips a cell to 0: a new spot is
  chosen on the lowest value within `robust_cells` around it, a kept one is worth the highest
  value around it;
- not crossed: two supporters that both take new spots exchange them when that shortens their
  walk by `untangle_gain` and each can take the other's (reach, kinds, region);
- clear of our other robots: our robots that are neither supporters nor the passer (a receiver
  waiting for the pass, a defender, a rebound waiter) discount the field within a smaller ramp
  (`mate_inner` .. `mate_outer`), so a supporter does not stand on a teammate's feet;
- out of our own ball's way: inside the cone from the ball to their goal posts a supporter
  would block the shot of the robot at the ball (the field counts `shot_cone_factor` there),
  and on the lane of a pass announced to another robot (`keep_clear`, from the team's pass
  board) it would block the pass (0 there);
- still going somewhere when nothing is reachable in time: a supporter far from its region (just
  assigned, or its region moved with the ball) has no cell it reaches before the pass, so it is
  planned on the field without the reach constraint (`SupportChoice.reachable` false) and walks
  toward the best spot; reach counts again once it gets there in time.

    planner = SupportPlanner.in_shared(ctx.shared)             # one per team, persists
    plan = planner.plan(world, [3, 5, 7], kinds="any", cache=ctx.shared)
    point, score, kind = plan[5]                               # SupportChoice unpacks

or, from a tactic that only knows its own robot (the others are found from the requests made
this frame and the last):

    choice = planner.request(world, robot.robot_id, "one_touch", cache=ctx.shared)

Both compute at most once per frame (the cache holds the frame's result). When every supporter
has a region whose bounds are known (a tuple, or a callable with a `bounds` attribute), only the
rectangle of grid cells covering the regions is evaluated; the choices are the same as on the
whole grid (cells outside a robot's region are 0 for it either way).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numba
import numpy as np

from smallsize.evaluation.pass_fields import (
    KINDS,
    N_KINDS,
    Grid,
    PassField,
    PassFieldParams,
    Workspace,
    field_grid,
    kind_indices,
    nearest_to,
    world_pass_field,
)

__all__ = ["SupportChoice", "SupportParams", "SupportPlanner", "move_time"]

PLANNER_KEY = "support_planner"  # shared-dict key of the team's planner
PLAN_KEY = "support_plan"  # shared-dict key of this frame's plan


@dataclass(frozen=True)
class SupportParams:
    """How supporters share the field. Units: m, s, m/s, m/s^2; scores are the field's."""

    field: PassFieldParams = field(default_factory=PassFieldParams)
    hysteresis: float = 0.15  # a new best must beat the kept point's value by 15 % ...
    hysteresis_abs: float = 0.002  # ... plus this (rad/s), so near-zero fields do not flicker
    discount_inner: float = 0.8  # m: another supporter's point takes everything this close
    discount_outer: float = 1.6  # m: and nothing beyond this
    prep_time: float = 1.0  # s the passer needs before the kick (reach: move <= pass + this)
    move_acc: float = 3.0  # m/s^2, the supporter's travel to p (from rest)
    move_speed: float = 2.0  # m/s
    memory: float = 1.0  # s a kept point survives without being planned
    robust_cells: int = 1  # choose on the minimum over this many grid cells around a point
    untangle_gain: float = 0.2  # m: swap two new targets when the walk gets this much shorter
    # Our robots outside the plan (not supporters, not the passer) take the area around them.
    mate_inner: float = 0.35  # m: no spot this close to another of our robots
    mate_outer: float = 0.9  # m: no discount beyond this
    # Not in the way of our own ball: inside the cone from the ball to their goal posts (grown
    # by `cone_margin`) a supporter would block the shot of the robot at the ball ...
    shot_cone_factor: float = 0.1  # ... so the field counts this much there (1: no rule)
    cone_margin: float = 0.09  # m, the robot's radius
    # ... and it keeps off the lanes of passes announced to other robots (`keep_clear`).
    lane_clear: float = 0.25  # m from the ball's path (robot radius + ball + tracking slack)


@dataclass(frozen=True)
class SupportChoice:
    """Where one supporter should be, with what kind of pass in mind."""

    robot_id: int
    point: np.ndarray  # (2,) m
    # The supporter's (reach, discount) field value the choice was made on: for a new spot the
    # lowest around it, for a kept one the highest around it (see SupportPlanner); 0: nothing.
    score: float
    kind: str  # one of pass_fields.KINDS; "" when the score is 0
    t_pass: float = math.inf  # s the pass of that kind needs to get there
    aim: np.ndarray | None = None  # (2,) where the shot from there would go
    kept: bool = False  # the point kept from the last frame (hysteresis)
    # False: no cell of its region is reachable before the pass; planned without the reach
    # constraint (the robot walks toward the best spot and is reachable once near it).
    reachable: bool = True

    def __iter__(self):
        """Unpacks as (point, score, kind)."""
        return iter((self.point, self.score, self.kind))


def move_time(dist, acc: float, vmax: float):
    """Travel time over dist from rest (accelerate to vmax, then cruise; no braking)."""
    dist = np.asarray(dist, float)
    t_acc = vmax / acc
    d_acc = 0.5 * vmax * t_acc
    return np.where(dist <= d_acc, np.sqrt(2.0 * dist / acc), t_acc + (dist - d_acc) / vmax)


@numba.njit(cache=True)
def _supporter_view(
    points,
    score,
    factor,
    t_pass,
    kind_mask,
    rx,
    ry,
    prep,
    acc,
    vmax,
    others,
    r_in,
    r_out,
    out,
    best_k,
):
    """out[i]: the best allowed kind's score at points[i] times factor[i], reachable in time by
    a robot at (rx, ry) and discounted near `others` (others[j] takes everything within r_in[j] and
    nothing beyond r_out[j]); best_k[i] that kind (-1 when none)."""
    t_acc = vmax / acc
    d_acc = 0.5 * vmax * t_acc
    n_k = score.shape[1]
    m = others.shape[0]
    r_out2 = np.empty(m)
    inv_span = np.empty(m)
    for j in range(m):
        r_out2[j] = r_out[j] * r_out[j]
        inv_span[j] = 1.0 / max(r_out[j] - r_in[j], 1e-9)
    for i in range(points.shape[0]):
        out[i] = 0.0
        best_k[i] = -1
        # Nothing of an allowed kind here (a hard constraint, no free angle, blocked lanes):
        # no discount or reach to work out.
        top = 0.0
        for k in range(n_k):
            if kind_mask[k] and score[i, k] > top:
                top = score[i, k]
        disc = factor[i]
        if top <= 0.0 or disc <= 0.0:
            continue
        px, py = points[i, 0], points[i, 1]
        for j in range(m):
            dx, dy = px - others[j, 0], py - others[j, 1]
            d2 = dx * dx + dy * dy
            if d2 < r_out2[j]:
                disc *= max(0.0, (math.sqrt(d2) - r_in[j]) * inv_span[j])
        if disc <= 0.0:
            continue
        dx, dy = px - rx, py - ry
        dist = math.sqrt(dx * dx + dy * dy)
        t_move = math.sqrt(2.0 * dist / acc) if dist <= d_acc else t_acc + (dist - d_acc) / vmax
        best = 0.0
        kb = -1
        for k in range(n_k):
            if kind_mask[k] and score[i, k] > best and t_move <= t_pass[i, k] + prep:
                best = score[i, k]
                kb = k
        out[i] = best * disc
        best_k[i] = kb


def _kinds_for(kinds, rid: int) -> tuple[int, ...]:
    if isinstance(kinds, Mapping):
        return kind_indices(kinds.get(rid))
    return kind_indices(kinds)


def _kinds_key(kinds, ids: Sequence[int]):
    return tuple((rid, _kinds_for(kinds, rid)) for rid in ids)


Region = tuple | Callable[[np.ndarray], np.ndarray]


def _clear_factor(field, pts, ball, ids, keep_clear, p: SupportParams, out) -> np.ndarray:
    """out (n,): the factor on the field for staying out of our own ball's way:
    `shot_cone_factor` in the cone from the ball to their goal posts (grown by `cone_margin`,
    while the ball is before their goal line), 0 on the lanes of passes announced to robots
    other than the supporters, else 1."""
    a, b = field.goal_posts(False)
    segs = [(*map(float, s0), *map(float, s1)) for rid, s0, s1 in keep_clear if int(rid) not in ids]
    seg_arr = np.array(segs, float).reshape(-1, 4)
    cone = p.shot_cone_factor < 1.0 and float(ball[0]) < float(a[0]) - 1e-6
    _clear_nb(
        pts,
        float(ball[0]),
        float(ball[1]),
        float(a[0]),
        float(a[1]),
        float(b[0]),
        float(b[1]),
        p.cone_margin,
        p.shot_cone_factor if cone else 1.0,
        seg_arr,
        p.lane_clear,
        out,
    )
    return out


@numba.njit(cache=True)
def _clear_nb(pts, bx, by, ax, ay, cx, cy, margin, cone_factor, segs, lane, out):
    """out[i]: cone_factor inside triangle (ball, a, c) grown by margin, 0 within `lane` of
    any segment (x0, y0, x1, y1) of segs, else 1."""
    tri = ((bx, by, ax, ay), (ax, ay, cx, cy), (cx, cy, bx, by))
    norms = np.empty(3)
    for e in range(3):
        dx, dy = tri[e][2] - tri[e][0], tri[e][3] - tri[e][1]
        norms[e] = max(math.sqrt(dx * dx + dy * dy), 1e-12)
    for i in range(pts.shape[0]):
        px, py = pts[i, 0], pts[i, 1]
        f = 1.0
        if cone_factor < 1.0:
            pos = True
            neg = True
            for e in range(3):
                x0, y0, x1, y1 = tri[e]
                sd = ((px - x0) * (y1 - y0) - (py - y0) * (x1 - x0)) / norms[e]
                pos = pos and sd >= -margin
                neg = neg and sd <= margin
            if pos or neg:
                f = cone_factor
        for j in range(segs.shape[0]):
            x0, y0, x1, y1 = segs[j, 0], segs[j, 1], segs[j, 2], segs[j, 3]
            ex, ey = x1 - x0, y1 - y0
            ee = max(ex * ex + ey * ey, 1e-12)
            t = min(max(((px - x0) * ex + (py - y0) * ey) / ee, 0.0), 1.0)
            qx, qy = px - (x0 + t * ex), py - (y0 + t * ey)
            if qx * qx + qy * qy < lane * lane:
                f = 0.0
                break
        out[i] = f


def _region_bounds(region: Region | None) -> tuple[float, float, float, float] | None:
    """(x0, y0, x1, y1) around a region; None when unknown (a callable without `bounds`)."""
    if region is None:
        return None
    if callable(region):
        b = getattr(region, "bounds", None)
        return None if b is None else tuple(float(v) for v in b)
    r = tuple(float(v) for v in region)
    if len(r) == 4:
        return (min(r[0], r[2]), min(r[1], r[3]), max(r[0], r[2]), max(r[1], r[3]))
    if len(r) == 3:
        return (r[0] - abs(r[2]), r[1] - abs(r[2]), r[0] + abs(r[2]), r[1] + abs(r[2]))
    return None


def _sub_grid(grid: Grid, ids, regions) -> Grid:
    """The rectangle of grid cells covering every supporter's region (bounds), or the grid."""
    if not ids:
        return grid
    boxes = [_region_bounds(regions.get(rid)) for rid in ids]
    if any(b is None or not all(math.isfinite(v) for v in b) for b in boxes):
        return grid
    x0 = min(b[0] for b in boxes)
    y0 = min(b[1] for b in boxes)
    x1 = max(b[2] for b in boxes)
    y1 = max(b[3] for b in boxes)
    xs, ys = grid.xs, grid.ys
    # One cell of margin: the robust choice looks at the neighbours of a region's edge cells.
    ix0 = max(int(np.searchsorted(xs, x0)) - 1, 0)
    ix1 = min(int(np.searchsorted(xs, x1, side="right")) + 1, len(xs))
    iy0 = max(int(np.searchsorted(ys, y0)) - 1, 0)
    iy1 = min(int(np.searchsorted(ys, y1, side="right")) + 1, len(ys))
    if ix1 <= ix0 or iy1 <= iy0:
        ix0, ix1, iy0, iy1 = 0, 1, 0, 1  # nothing of the field: one cell (scores 0 there)
    if (ix0, ix1, iy0, iy1) == (0, len(xs), 0, len(ys)):
        return grid
    key = (id(grid), ix0, ix1, iy0, iy1)
    hit = _SUB_GRIDS.get(key)
    if hit is not None and hit[0] is grid:
        return hit[1]
    if len(_SUB_GRIDS) >= 256:
        _SUB_GRIDS.clear()
    sub = _cut(grid, ix0, ix1, iy0, iy1)
    _SUB_GRIDS[key] = (grid, sub)
    return sub


_SUB_GRIDS: dict[tuple, tuple[Grid, Grid]] = {}


def _cut(grid: Grid, ix0: int, ix1: int, iy0: int, iy1: int) -> Grid:
    xs = grid.xs[ix0:ix1].copy()
    ys = grid.ys[iy0:iy1].copy()
    nx = len(grid.xs)
    full = grid.points.reshape(len(grid.ys), nx, 2)
    pts = np.ascontiguousarray(full[iy0:iy1, ix0:ix1].reshape(-1, 2))
    for a in (xs, ys, pts):
        a.flags.writeable = False
    return Grid(xs, ys, pts)


def _region_mask(region: Region | None, pts: np.ndarray) -> np.ndarray | None:
    """Bool mask of points inside a region: (x0, y0, x1, y1), (cx, cy, r) or a callable."""
    if region is None:
        return None
    if callable(region):
        return np.asarray(region(pts), bool)
    r = tuple(float(v) for v in region)
    if len(r) == 4:
        x0, x1 = min(r[0], r[2]), max(r[0], r[2])
        y0, y1 = min(r[1], r[3]), max(r[1], r[3])
        return (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
    if len(r) == 3:
        return np.hypot(pts[:, 0] - r[0], pts[:, 1] - r[1]) <= r[2]
    raise ValueError(f"a region is (x0, y0, x1, y1), (cx, cy, r) or a callable, not {region!r}")


class SupportPlanner:
    """The team's supporters on the pass field: one plan per frame, with memory (hysteresis)."""

    def __init__(self, params: SupportParams | None = None) -> None:
        self.params = params or SupportParams()
        # robot id -> (kept point, kind, time it was last planned)
        self._kept: dict[int, tuple[np.ndarray, str, float]] = {}
        self._requests: dict[int, object] = {}  # this frame's request() callers and kinds
        self._last_requests: dict[int, object] = {}
        self._regions: dict[int, Region] = {}
        self._last_regions: dict[int, Region] = {}
        self._request_frame = None
        self._request_plan: tuple | None = None  # (frame, plan) made by request()
        self._workspace = Workspace()
        self._factor: np.ndarray | None = None  # the frame's keep-clear factor per point
        # The frame's field (its arrays are reused by the next plan: copy to keep), on the field
        # grid, or on the rectangle of it that covers the supporters' regions when every one
        # has a region with bounds (last_field.points, last_field.grid_shape).
        self.last_field: PassField | None = None
        self.last_views: dict[int, np.ndarray] = {}  # robot id -> its field on those points

    @classmethod
    def in_shared(cls, shared: dict, params: SupportParams | None = None) -> SupportPlanner:
        """The planner kept in a team's shared dict (created on first use)."""
        planner = shared.get(PLANNER_KEY)
        if not isinstance(planner, cls):
            planner = shared[PLANNER_KEY] = cls(params)
        return planner

    def reset(self, robot_id: int | None = None) -> None:
        """Forget the kept point of one robot (or of all)."""
        if robot_id is None:
            self._kept.clear()
        else:
            self._kept.pop(robot_id, None)

    # ----- the frame's plan -------------------------------------------------------------------

    def plan(
        self,
        world,
        supporters: Iterable[int],
        kinds=None,
        cache: dict | None = None,
        passer_id: int | None = None,
        regions: Mapping[int, Region] | None = None,
        pass_from=None,
        keep_clear: Sequence[tuple] = (),
    ) -> dict[int, SupportChoice]:
        """{robot id: SupportChoice} for every supporter that is on the field.

        keep_clear: (receiver id, (ax, ay), (bx, by)) pass lanes to stay off (announced passes);
        a supporter that is the receiver itself ignores its own lane.

        kinds: None (all), a kind or alias ("any", "flat", "chip", "one_touch", ...), a list of
        them, or {robot id: any of those}. regions: {robot id: (x0, y0, x1, y1) | (cx, cy, r) |
        callable(points) -> bool} limits where that robot may go. cache: a dict that lives for
        the frame or longer (ctx.shared): the same frame and arguments return the stored plan.
        """
        ids = sorted({int(r) for r in supporters if world.our_robot(int(r)) is not None})
        key = (
            float(world.t),
            int(world.frame_number),
            tuple(ids),
            _kinds_key(kinds, ids),
            passer_id,
            None if regions is None else tuple(sorted((k, repr(v)) for k, v in regions.items())),
            None if pass_from is None else tuple(np.asarray(pass_from, float).tolist()),
            tuple((int(r), *map(float, a), *map(float, b)) for r, a, b in keep_clear),
        )
        if cache is not None:
            entry = cache.get(PLAN_KEY)
            if entry is not None and entry.get("key") == key:
                return entry["result"]
        result = self._plan(world, ids, kinds, passer_id, regions or {}, pass_from, keep_clear)
        if cache is not None:
            cache[PLAN_KEY] = {"key": key, "result": result}
        return result

    def request(
        self,
        world,
        robot_id: int,
        kind=None,
        cache: dict | None = None,
        passer_id: int | None = None,
        region: Region | None = None,
        keep_clear: Sequence[tuple] = (),
    ) -> SupportChoice | None:
        """This robot's choice, planned together with every robot that requested this frame or
        the last one (tactics that each know only their own robot). None if it is not on the
        field.

        The frame's plan is made at the first request, with the robots (and their kinds and
        regions) that asked last frame; later requests of the frame are answered from it. Only
        a robot that was not in it (it did not ask last frame) makes the frame plan again.
        """
        frame = (float(world.t), int(world.frame_number))
        if frame != self._request_frame:
            self._last_requests, self._requests = self._requests, {}
            self._last_regions, self._regions = self._regions, {}
            self._request_frame = frame
        self._requests[robot_id] = kind
        if region is not None:
            self._regions[robot_id] = region
        if self._request_plan is not None and self._request_plan[0] == frame:
            choice = self._request_plan[1].get(robot_id)
            if choice is not None or world.our_robot(robot_id) is None:
                return choice
        kinds = {**self._last_requests, **self._requests}
        all_regions = {**self._last_regions, **self._regions}
        regions = {rid: all_regions[rid] for rid in kinds if rid in all_regions}
        plan = self.plan(
            world, kinds, kinds, cache, passer_id, regions or None, keep_clear=keep_clear
        )
        self._request_plan = (frame, plan)
        return plan.get(robot_id)

    # ----- the work ---------------------------------------------------------------------------

    def _plan(
        self, world, ids, kinds, passer_id, regions, pass_from, keep_clear=()
    ) -> dict[int, SupportChoice]:
        p = self.params
        # Only the cells some supporter may take are evaluated: the part of the field grid
        # that covers every supporter's region (the whole grid when one has none).
        grid = _sub_grid(field_grid(world.field, p.field.resolution), ids, regions)
        pts = grid.points
        pf = world_pass_field(world, ids, passer_id, pts, p.field, pass_from, self._workspace)
        pf.grid_shape = grid.shape
        self.last_field = pf
        self.last_views = {}
        if passer_id is None:
            passer_id = nearest_to(world.ours, pf.ball)
        factor = _clear_factor(world.field, pts, pf.ball, ids, keep_clear, p, np.empty(len(pts)))
        self._factor = factor
        # Our robots outside the plan: a smaller discount around where they stand.
        mates = [
            np.asarray(r.pos, float)
            for r in world.ours
            if r.robot_id not in ids and r.robot_id != passer_id and np.all(np.isfinite(r.pos))
        ]
        chosen: dict[int, np.ndarray] = {}
        result: dict[int, SupportChoice] = {}
        cells: dict[int, tuple[int, float, bool]] = {}  # robot -> (cell, value, kept)
        kinds_at: dict[int, np.ndarray] = {}
        unreachable: set[int] = set()
        out = np.empty(len(pts))
        best_k = np.empty(len(pts), np.int64)
        for rid in ids:
            robot = world.our_robot(rid)
            others = []
            for other in ids:
                if other == rid:
                    continue
                if other in chosen:
                    others.append(chosen[other])
                elif self._kept.get(other) is not None:
                    others.append(self._kept[other][0])
                else:
                    others.append(np.asarray(world.our_robot(other).pos, float))
            n_sup = len(others)
            others_arr = np.ascontiguousarray(np.array(others + mates, float).reshape(-1, 2))
            r_in = np.empty(len(others_arr))
            r_out = np.empty(len(others_arr))
            r_in[:n_sup], r_out[:n_sup] = p.discount_inner, p.discount_outer
            r_in[n_sup:], r_out[n_sup:] = p.mate_inner, p.mate_outer
            mask = np.zeros(N_KINDS, np.bool_)
            mask[list(_kinds_for(kinds, rid))] = True
            region_ok = _region_mask(regions.get(rid), pts)
            rx, ry = float(robot.pos[0]), float(robot.pos[1])
            i_kept = _cell_of(grid, self._kept[rid][0]) if rid in self._kept else None
            if i_kept is not None and np.hypot(*(pts[i_kept] - self._kept[rid][0])) > 0.75 * (
                p.field.resolution * math.sqrt(2.0)
            ):
                i_kept = None  # the kept point is off the evaluated cells
            reachable = True
            for prep in (p.prep_time, math.inf):  # the second pass: nothing reachable in time
                _supporter_view(
                    pts,
                    pf.score,
                    factor,
                    pf.t_pass,
                    mask,
                    rx,
                    ry,
                    prep,
                    p.move_acc,
                    p.move_speed,
                    others_arr,
                    r_in,
                    r_out,
                    out,
                    best_k,
                )
                if region_ok is not None:
                    out *= region_ok
                # Best spots lie at the edge of a blocked lane or shot, where a centimetre of
                # noise flips a cell to 0. A new spot is chosen on the worst value around it
                # (robust); the kept one is worth the best value around it (the robot can
                # adjust by a cell), so it is not dropped because its edge moved a little.
                i_new, v_new, v_kept = _choose(
                    out.reshape(grid.shape), p.robust_cells, -1 if i_kept is None else i_kept
                )
                if v_new > 0.0 or v_kept > 0.0 or prep == math.inf:
                    break
                reachable = False
            if not reachable:
                unreachable.add(rid)
            view = out.copy()
            self.last_views[rid] = view
            keep = (
                i_kept is not None
                and v_kept > 0.0
                and (v_new <= v_kept * (1.0 + p.hysteresis) + p.hysteresis_abs)
            )
            i = i_kept if keep else i_new
            value = v_kept if keep else v_new
            if value <= 0.0:
                # Nothing worth going for: stay at the kept point or where the robot is.
                point = self._kept[rid][0] if rid in self._kept else np.asarray(robot.pos, float)
                self._kept.pop(rid, None)
                chosen[rid] = np.asarray(point, float).copy()
                result[rid] = SupportChoice(rid, chosen[rid], 0.0, "", reachable=reachable)
                continue
            kinds_at[rid] = best_k.copy()
            cells[rid] = (i, value, keep)
            chosen[rid] = pts[i].copy()
        self._untangle(world, ids, cells, kinds_at, pf, kinds, regions, unreachable)
        for rid in ids:
            if rid not in cells:
                continue
            i, value, keep = cells[rid]
            k = int(kinds_at[rid][i])
            if k < 0:  # the cell itself is 0 where its neighbourhood is not: the best kind
                mask = np.zeros(N_KINDS, np.bool_)
                mask[list(_kinds_for(kinds, rid))] = True
                k = int(np.argmax(np.where(mask, pf.score[i] * factor[i], -1.0)))
            point = pts[i].copy()
            self._kept[rid] = (point, KINDS[k], float(world.t))
            result[rid] = SupportChoice(
                rid,
                point,
                value,
                KINDS[k],
                float(pf.t_pass[i, k]),
                pf.aim[i].copy(),
                keep,
                rid not in unreachable,
            )
        for rid in list(self._kept):  # forget robots that have not been planned for a while
            if float(world.t) - self._kept[rid][2] > p.memory:
                del self._kept[rid]
        return {rid: result[rid] for rid in ids}

    def _untangle(self, world, ids, cells, kinds_at, pf, kinds, regions, unreachable) -> None:
        """Swap two new targets when that shortens the walk (crossing paths waste time): the
        field's spots are shared, only who goes where changes. Kept targets stay, and so do
        the targets of robots planned without the reach constraint."""
        p = self.params
        pts = pf.points
        fresh = [r for r in ids if r in cells and not cells[r][2] and r not in unreachable]

        def can_take(rid: int, i: int) -> int:
            """The best kind robot rid can receive at cell i (reach, kinds, region), or -1."""
            pos = np.asarray(world.our_robot(rid).pos, float)
            region_ok = _region_mask(regions.get(rid), pts[i : i + 1])
            if region_ok is not None and not region_ok[0]:
                return -1
            t = float(move_time(np.hypot(*(pts[i] - pos)), p.move_acc, p.move_speed))
            best, kb = 0.0, -1
            for k in _kinds_for(kinds, rid):
                v = pf.score[i, k] * self._factor[i]
                if v > best and t <= pf.t_pass[i, k] + p.prep_time:
                    best, kb = v, k
            return kb

        for _ in range(len(fresh)):
            swapped = False
            for ai, a in enumerate(fresh):
                for b in fresh[ai + 1 :]:
                    (ia, va, _), (ib, vb, _) = cells[a], cells[b]
                    pa = np.asarray(world.our_robot(a).pos)
                    pb = np.asarray(world.our_robot(b).pos)
                    now = np.hypot(*(pa - pts[ia])) + np.hypot(*(pb - pts[ib]))
                    then = np.hypot(*(pa - pts[ib])) + np.hypot(*(pb - pts[ia]))
                    if then >= now - p.untangle_gain:
                        continue
                    ka, kb = can_take(a, ib), can_take(b, ia)
                    if ka < 0 or kb < 0:
                        continue
                    cells[a], cells[b] = (ib, vb, False), (ia, va, False)
                    kinds_at[a] = np.full(len(pts), ka, np.int64)
                    kinds_at[b] = np.full(len(pts), kb, np.int64)
                    swapped = True
            if not swapped:
                break


@numba.njit(cache=True)
def _choose(view, cells, kept):
    """(cell with the highest neighbourhood minimum, that minimum, the neighbourhood maximum
    at cell `kept` (0 when kept < 0)) on a 2D grid; outside the grid counts as 0."""
    ny, nx = view.shape
    rows = np.empty((ny, nx))
    for y in range(ny):
        for x in range(nx):
            m = view[y, x]
            for d in range(-cells, cells + 1):
                xx = x + d
                v = view[y, xx] if 0 <= xx < nx else 0.0
                if v < m:
                    m = v
            rows[y, x] = m
    best = -1.0
    best_i = 0
    for y in range(ny):
        for x in range(nx):
            m = rows[y, x]
            for d in range(-cells, cells + 1):
                yy = y + d
                v = rows[yy, x] if 0 <= yy < ny else 0.0
                if v < m:
                    m = v
            if m > best:
                best = m
                best_i = y * nx + x
    v_kept = 0.0
    if kept >= 0:
        ky, kx = kept // nx, kept % nx
        for y in range(max(ky - cells, 0), min(ky + cells + 1, ny)):
            for x in range(max(kx - cells, 0), min(kx + cells + 1, nx)):
                v_kept = max(v_kept, view[y, x])
    return best_i, max(best, 0.0), v_kept


def _cell_of(grid, point) -> int:
    """Index of the grid cell nearest `point`."""
    xs, ys = grid.xs, grid.ys
    nx, ny = len(xs), len(ys)
    x0, y0 = float(xs[0]), float(ys[0])
    dx = float(xs[1]) - x0 if nx > 1 else 1.0
    dy = float(ys[1]) - y0 if ny > 1 else 1.0
    ix = min(max(round((float(point[0]) - x0) / dx), 0), nx - 1)
    iy = min(max(round((float(point[1]) - y0) / dy), 0), ny - 1)
    return int(iy * nx + ix)
