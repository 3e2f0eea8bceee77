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
  walk by `untangle_gain` and each can take the other's (reach, kinds, region).

    planner = SupportPlanner.in_shared(ctx.shared)             # one per team, persists
    plan = planner.plan(world, [3, 5, 7], kinds="any", cache=ctx.shared)
    point, score, kind = plan[5]                               # SupportChoice unpacks

or, from a tactic that only knows its own robot (the others are found from the requests made
this frame and the last):

    choice = planner.request(world, robot.robot_id, "one_touch", cache=ctx.shared)

Both compute at most once per frame (the cache holds the frame's result).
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
    PassField,
    PassFieldParams,
    Workspace,
    field_grid,
    kind_indices,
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
    points, score, t_pass, kind_mask, rx, ry, prep, acc, vmax, others, r_in, r_out, out, best_k
):
    """out[i]: the best allowed kind's score at points[i], reachable in time by a robot at
    (rx, ry) and discounted near `others`; best_k[i] that kind (-1 when none)."""
    t_acc = vmax / acc
    d_acc = 0.5 * vmax * t_acc
    span = max(r_out - r_in, 1e-9)
    for i in range(points.shape[0]):
        px, py = points[i, 0], points[i, 1]
        disc = 1.0
        for j in range(others.shape[0]):
            dx, dy = px - others[j, 0], py - others[j, 1]
            d2 = dx * dx + dy * dy
            if d2 < r_out * r_out:
                disc *= max(0.0, (math.sqrt(d2) - r_in) / span)
        best = 0.0
        kb = -1
        if disc > 0.0:
            dx, dy = px - rx, py - ry
            dist = math.sqrt(dx * dx + dy * dy)
            t_move = math.sqrt(2.0 * dist / acc) if dist <= d_acc else t_acc + (dist - d_acc) / vmax
            for k in range(score.shape[1]):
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
        # The frame's field on the grid (its arrays are reused by the next plan: copy to keep).
        self.last_field: PassField | None = None
        self.last_views: dict[int, np.ndarray] = {}  # robot id -> its field on the grid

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
    ) -> dict[int, SupportChoice]:
        """{robot id: SupportChoice} for every supporter that is on the field.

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
        )
        if cache is not None:
            entry = cache.get(PLAN_KEY)
            if entry is not None and entry.get("key") == key:
                return entry["result"]
        result = self._plan(world, ids, kinds, passer_id, regions or {}, pass_from)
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
        plan = self.plan(world, kinds, kinds, cache, passer_id, regions or None)
        self._request_plan = (frame, plan)
        return plan.get(robot_id)

    # ----- the work ---------------------------------------------------------------------------

    def _plan(self, world, ids, kinds, passer_id, regions, pass_from) -> dict[int, SupportChoice]:
        p = self.params
        grid = field_grid(world.field, p.field.resolution)
        pts = grid.points
        pf = world_pass_field(world, ids, passer_id, pts, p.field, pass_from, self._workspace)
        pf.grid_shape = grid.shape
        self.last_field = pf
        self.last_views = {}
        chosen: dict[int, np.ndarray] = {}
        result: dict[int, SupportChoice] = {}
        cells: dict[int, tuple[int, float, bool]] = {}  # robot -> (cell, value, kept)
        kinds_at: dict[int, np.ndarray] = {}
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
            mask = np.zeros(N_KINDS, np.bool_)
            mask[list(_kinds_for(kinds, rid))] = True
            _supporter_view(
                pts,
                pf.score,
                pf.t_pass,
                mask,
                float(robot.pos[0]),
                float(robot.pos[1]),
                p.prep_time,
                p.move_acc,
                p.move_speed,
                np.ascontiguousarray(np.array(others, float).reshape(-1, 2)),
                p.discount_inner,
                p.discount_outer,
                out,
                best_k,
            )
            region_ok = _region_mask(regions.get(rid), pts)
            if region_ok is not None:
                out *= region_ok
            view = out.copy()
            self.last_views[rid] = view
            # Best spots lie at the edge of a blocked lane or shot, where a centimetre of noise
            # flips a cell to 0. A new spot is chosen on the worst value around it (robust);
            # the kept one is worth the best value around it (the robot can adjust by a cell),
            # so it is not dropped because its edge moved a little.
            i_kept = _cell_of(grid, self._kept[rid][0]) if rid in self._kept else None
            i_new, v_new, v_kept = _choose(
                view.reshape(grid.shape), p.robust_cells, -1 if i_kept is None else i_kept
            )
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
                result[rid] = SupportChoice(rid, chosen[rid], 0.0, "")
                continue
            kinds_at[rid] = best_k.copy()
            cells[rid] = (i, value, keep)
            chosen[rid] = pts[i].copy()
        self._untangle(world, ids, cells, kinds_at, pf, kinds, regions)
        for rid in ids:
            if rid not in cells:
                continue
            i, value, keep = cells[rid]
            k = int(kinds_at[rid][i])
            if k < 0:  # the cell itself is 0 where its neighbourhood is not: the best kind
                mask = np.zeros(N_KINDS, np.bool_)
                mask[list(_kinds_for(kinds, rid))] = True
                k = int(np.argmax(np.where(mask, pf.score[i], -1.0)))
            point = pts[i].copy()
            self._kept[rid] = (point, KINDS[k], float(world.t))
            result[rid] = SupportChoice(
                rid, point, value, KINDS[k], float(pf.t_pass[i, k]), pf.aim[i].copy(), keep
            )
        for rid in list(self._kept):  # forget robots that have not been planned for a while
            if float(world.t) - self._kept[rid][2] > p.memory:
                del self._kept[rid]
        return {rid: result[rid] for rid in ids}

    def _untangle(self, world, ids, cells, kinds_at, pf, kinds, regions) -> None:
        """Swap two new targets when that shortens the walk (crossing paths waste time): the
        field's spots are shared, only who goes where changes. Kept targets stay."""
        p = self.params
        pts = pf.points
        fresh = [r for r in ids if r in cells and not cells[r][2]]

        def can_take(rid: int, i: int) -> int:
            """The best kind robot rid can receive at cell i (reach, kinds, region), or -1."""
            pos = np.asarray(world.our_robot(rid).pos, float)
            region_ok = _region_mask(regions.get(rid), pts[i : i + 1])
            if region_ok is not None and not region_ok[0]:
                return -1
            t = float(move_time(np.hypot(*(pts[i] - pos)), p.move_acc, p.move_speed))
            best, kb = 0.0, -1
            for k in _kinds_for(kinds, rid):
                if pf.score[i, k] > best and t <= pf.t_pass[i, k] + p.prep_time:
                    best, kb = pf.score[i, k], k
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
    dx = xs[1] - xs[0] if len(xs) > 1 else 1.0
    dy = ys[1] - ys[0] if len(ys) > 1 else 1.0
    ix = int(np.clip(round((float(point[0]) - xs[0]) / dx), 0, len(xs) - 1))
    iy = int(np.clip(round((float(point[1]) - ys[0]) / dy), 0, len(ys) - 1))
    return iy * len(xs) + ix
