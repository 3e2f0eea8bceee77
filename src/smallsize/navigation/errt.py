"""ERRT path planning (Bruce & Veloso, "Real-time randomized path planning for robot navigation",
IROS 2002), vectorized for NumPy, and the plain RRT it is compared with.

What ERRT adds to an RRT, as CMDragons' planner does it (algorithms.md 2.1):
- goal bias: with probability `p_goal` an extension heads for the goal (from the tree node
  nearest to it);
- a waypoint cache: with probability `p_waypoint` it heads for a point of an earlier solution, so
  that replanning every frame finds last frame's way around the obstacles again at once;
- otherwise it heads for a uniform random state in the planning bounds.

Each extension advances in fixed steps of `step` from the tree node nearest its target, until it
reaches the target, touches an obstacle or has made `max_steps` steps (EXTEND repeated, as in
RRT-Connect's CONNECT); every step's end becomes a node, and a reached target always does.
Python pays per NumPy call rather than per number, so the planner runs `batch` extensions at once
per round, and `plan_many` runs the rounds of several robots in lockstep: one nearest-node search
and one exact ray cast (`ObstacleSet.ray_cast`, with a per-robot obstacle mask) for all of them.
The same cast checks, for every extension target, the straight line from the target to the goal;
a robot's plan is done when one of its extensions reaches a target that sees the goal (the goal
itself included), the cheapest such way winning. The path is then shortcut-smoothed (from each
vertex, jump to the farthest vertex in sight), and its corners go into the cache.

Replanning every frame: the first round of a plan tries the last solution first, in the same
cast: its corners and points pulled from them toward the straight line through their neighbours
(one-corner paths), or its whole corner chain and pulled-in and corner-dropped variants of it
(longer paths), with a bonus (`prefer_last`) so that a marginally shorter new way does not make
the robot switch sides of an obstacle. A plan that still holds is found at once, and the path
tightens around the obstacles from frame to frame.

A robot that starts inside an obstacle may leave it (the ray cast lets a segment out of the
obstacle that contains its origin when it heads outward); a goal inside an obstacle is moved to the
nearest free point (plus `goal_clearance`) first. A goal that cannot be reached within
`max_rounds` gives the path to the tree node nearest to it. Everything random comes from the
`numpy.random.Generator` passed in, so a plan is reproducible.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from smallsize.navigation.obstacles import ObstacleSet

__all__ = ["ERRTParams", "PlanResult", "Planner", "WaypointCache", "plain_rrt_params"]


@dataclass(frozen=True)
class ERRTParams:
    """ERRT settings. Probabilities are per extension; lengths in m."""

    # Share of extensions aimed at the goal (CMDragons'02 forks use 0.1-0.15).
    p_goal: float = 0.15
    # Share aimed at a cached waypoint of an earlier solution (forks use 0.5-0.75).
    p_waypoint: float = 0.6
    # Fixed extension step, about a robot diameter (CMDragons forks: robot size or 0.1 m).
    step: float = 0.2
    # Steps one extension may take toward its target (bounds how far the tree grows per try).
    max_steps: int = 8
    # Extensions tried together in one vectorized round.
    batch: int = 12
    # Rounds before giving up (a partial path toward the goal is returned then): bounds the
    # worst case, about 0.1 ms a round; more rounds hardly ever succeed where 5 failed.
    max_rounds: int = 5
    # Tree size limit (CMDragons-derived code uses 150-500 nodes).
    max_nodes: int = 400
    # Waypoint cache slots per robot (a ZJUNlict-style fork keeps 80).
    cache_size: int = 64
    # After a failed plan, chance of still caching its partial path (CMDragons: 0.1).
    p_cache_failed: float = 0.1
    # Nodes stop this far short of the first contact, so that they are strictly free.
    clearance: float = 1e-3
    # A goal inside an obstacle moves this far beyond the nearest boundary: right on it, only
    # lines from outside could reach it.
    goal_clearance: float = 0.02
    # Shortcut smoothing of the found path (off only to study the raw tree).
    smooth: bool = True
    # With each solution's corners the cache also keeps this many points on the way from each
    # corner to the straight line through its neighbours, and the next plan tries the last
    # solution's points first: replanning every frame then tightens the path around the
    # obstacles frame by frame, at no extra cost (they share the first round's ray cast).
    pull_in: int = 3
    # A route through the last solution's points counts this much shorter (m) when the plans
    # are compared, so that the robot does not switch sides of an obstacle for a marginal gain.
    prefer_last: float = 0.25


def plain_rrt_params(base: ERRTParams | None = None) -> ERRTParams:
    """The same planner without goal bias and without the waypoint cache: a plain RRT."""
    from dataclasses import replace

    return replace(base or ERRTParams(), p_goal=0.0, p_waypoint=0.0)


class WaypointCache:
    """Points of past solutions, for one robot (ERRT's waypoint cache)."""

    def __init__(self, size: int) -> None:
        self.points = np.zeros((max(size, 1), 2))
        self.count = 0
        # The last solution's corners and their pulled-in variants, tried first next time.
        self.recent = np.zeros((0, 2))
        # The last solution's corners in order: next time its whole chain is re-checked too.
        self.corners = np.zeros((0, 2))

    def sample(self, rng: np.random.Generator, k: int) -> np.ndarray:
        return self.points[(rng.random(k) * self.count).astype(np.int64)]

    def write(self, pts: np.ndarray, rng: np.random.Generator) -> None:
        """Store points: into free slots while there are any, else into random slots."""
        pts = np.asarray(pts, dtype=np.float64).reshape(-1, 2)[: len(self.points)]
        n = len(pts)
        if n == 0:
            return
        free = len(self.points) - self.count
        if free >= n:
            self.points[self.count : self.count + n] = pts
            self.count += n
            return
        self.points[self.count :] = pts[:free]
        self.count = len(self.points)
        rest = pts[free:]
        self.points[rng.integers(0, len(self.points), size=len(rest))] = rest

    def clear(self) -> None:
        self.count = 0
        self.recent = np.zeros((0, 2))
        self.corners = np.zeros((0, 2))


@dataclass(frozen=True)
class PlanResult:
    """One plan. `path` runs from the start to `goal` (or to the tree's best node on failure)."""

    path: np.ndarray  # (k, 2), k >= 1: path[0] is the start
    goal: np.ndarray  # (2,) the goal used: the requested one, or the nearest free point to it
    reached: bool  # the path ends at the goal
    direct: bool  # the straight line was free (no tree was grown)
    goal_moved: bool  # the requested goal was inside an obstacle
    nodes: int = 1  # tree size
    rounds: int = 0  # vectorized extension rounds run
    debug: dict = field(default_factory=dict)

    @property
    def length(self) -> float:
        if len(self.path) < 2:
            return 0.0
        d = np.diff(self.path, axis=0)
        return float(np.hypot(d[:, 0], d[:, 1]).sum())


class Planner:
    """ERRT (or, with `plain_rrt_params`, a plain RRT). Stateless: the caches are passed in."""

    def __init__(self, params: ERRTParams | None = None) -> None:
        self.params = params or ERRTParams()

    def plan(
        self,
        start: np.ndarray,
        goal: np.ndarray,
        obstacles: ObstacleSet,
        rng: np.random.Generator,
        cache: WaypointCache | None = None,
        direct_blocked: bool = False,
    ) -> PlanResult:
        """A collision-free path from start to goal (or toward it) through `obstacles`.

        direct_blocked: the caller already knows the goal is free and its straight line blocked
        (the navigator checks all robots' lines in one query), so neither is checked again.
        """
        start = np.asarray(start, dtype=np.float64).reshape(1, 2)
        goal = np.asarray(goal, dtype=np.float64).reshape(1, 2)
        return self.plan_many(start, goal, obstacles, rng, [cache], None, direct_blocked)[0]

    def plan_many(
        self,
        starts: np.ndarray,
        goals: np.ndarray,
        obstacles: ObstacleSet,
        rng: np.random.Generator,
        caches: list[WaypointCache | None],
        masks: np.ndarray | None = None,
        direct_blocked: bool = False,
    ) -> list[PlanResult]:
        """Plans for n robots at once, in lockstep: every round's ray casts for all of them are
        one query. masks: (n, len(obstacles)) which obstacles count for each robot (None: all
        count for all). Each robot's plan is the one `plan` would make for it alone."""
        p = self.params
        starts = np.array(starts, dtype=np.float64).reshape(-1, 2)
        goals = np.array(goals, dtype=np.float64).reshape(-1, 2)
        n = len(starts)
        M = len(obstacles)
        if masks is None:
            masks = np.ones((n, M), dtype=bool)
        goal_moved = np.zeros(n, dtype=bool)
        direct = np.zeros(n, dtype=bool)
        if not direct_blocked:
            # One cast: each straight line, and a zero-length ray at each goal (0: inside).
            t = obstacles.ray_cast(
                np.concatenate([starts, goals]),
                np.concatenate([goals, goals]),
                np.concatenate([masks, masks]),
            )
            goal_moved = t[n:] < 1.0
            for i in np.flatnonzero(goal_moved):
                goals[i] = obstacles.nearest_free(goals[i], masks[i], p.goal_clearance)
            direct = t[:n] >= 1.0
            if goal_moved.any():
                gm = np.flatnonzero(goal_moved)
                direct[gm] = obstacles.ray_cast(starts[gm], goals[gm], masks[gm]) >= 1.0
        results: list[PlanResult | None] = [None] * n
        for i in np.flatnonzero(direct):
            results[i] = PlanResult(
                np.stack([starts[i], goals[i]]), goals[i], True, True, bool(goal_moved[i])
            )
        todo = np.flatnonzero(~direct)
        if len(todo) == 0:
            return results  # type: ignore[return-value]

        # ----- trees, one row per robot still to plan -------------------------------------
        m0 = len(todo)
        N, B = p.max_nodes, p.batch
        nx = np.zeros((m0, N))
        ny = np.zeros((m0, N))
        parent = np.full((m0, N), -1, dtype=np.int64)
        cost = np.zeros((m0, N))
        nx[:, 0], ny[:, 0] = starts[todo, 0], starts[todo, 1]
        count = np.ones(m0, dtype=np.int64)
        g_todo = goals[todo]
        mask_todo = masks[todo]
        use_wp = p.p_waypoint > 0.0
        wp_count = np.zeros(m0, dtype=np.int64)
        wp_pts = np.zeros((m0, 1, 2))
        if use_wp:
            size = max((c.points.shape[0] for c in caches if c is not None), default=1)
            wp_pts = np.zeros((m0, size, 2))
            for r, i in enumerate(todo):
                c = caches[i]
                if c is not None and c.count:
                    wp_pts[r, : c.count] = c.points[: c.count]
                    wp_count[r] = c.count
        x0, x1, y0, y1 = obstacles.bounds
        lo = np.array([x0, y0])
        span = np.array([x1 - x0, y1 - y0])
        step = p.step
        found_node = np.full(m0, -1, dtype=np.int64)
        found_via = np.zeros((m0, 2))
        rounds = np.zeros(m0, dtype=np.int64)
        act = np.arange(m0)  # rows still searching
        recent = {}
        chains = {}  # row -> the last solution's chain start, corners..., goal (2+ corners)
        if use_wp:
            for r, i in enumerate(todo):
                c = caches[i]
                if c is not None and len(c.recent):
                    recent[r] = c.recent[:B]
                if c is not None and len(c.corners) >= 2:
                    ch = np.concatenate([starts[i][None], c.corners, goals[i][None]])
                    chains[r] = _chain_variants(ch, p.pull_in)
        found_chain: dict[int, np.ndarray] = {}
        first_round = True
        for _ in range(p.max_rounds):
            m = len(act)
            if m == 0:
                break
            rounds[act] += 1
            u = rng.random((m, B))
            targets = lo + span * rng.random((m, B, 2))
            is_goal = u < p.p_goal
            if use_wp:
                is_wp = (~is_goal) & (u < p.p_goal + p.p_waypoint) & (wp_count[act] > 0)[:, None]
                if is_wp.any():
                    pick = (rng.random((m, B)) * wp_count[act][:, None]).astype(np.int64)
                    wp = wp_pts[act[:, None], pick]
                    targets = np.where(is_wp[..., None], wp, targets)
            gt = g_todo[act]
            targets = np.where(is_goal[..., None], gt[:, None, :], targets)
            bonus = None
            if first_round:
                # The last solution's points go first: a plan that still holds is found at once.
                bonus = np.zeros((m, B))
                for r, pts in recent.items():
                    targets[r, : len(pts)] = pts
                    bonus[r, : len(pts)] = p.prefer_last
                first_round = False
            # Nearest node of each robot's tree to each of its targets.
            top = int(count[act].max())
            ax, ay = nx[act, :top], ny[act, :top]
            d2 = (targets[:, :, 0:1] - ax[:, None, :]) ** 2 + (
                targets[:, :, 1:2] - ay[:, None, :]
            ) ** 2
            if (count[act] < top).any():
                d2 += np.where(np.arange(top)[None, :] >= count[act][:, None], np.inf, 0.0)[:, None]
            oi = d2.argmin(axis=2)  # (m, B)
            rows_m = np.arange(m)[:, None]
            origins = np.empty((m, B, 2))
            origins[..., 0] = ax[rows_m, oi]
            origins[..., 1] = ay[rows_m, oi]
            # One cast for all robots: the extensions, and each target's line to its goal.
            flat_o = origins.reshape(-1, 2)
            flat_t = targets.reshape(-1, 2)
            rows_mask = np.repeat(mask_todo[act], B, axis=0)
            seg_a = [flat_o, flat_t]
            seg_b = [flat_t, np.repeat(gt, B, axis=0)]
            seg_m = [rows_mask, rows_mask]
            chain_rows = []
            if bonus is not None and chains:
                # The last solution's whole chain, re-checked in the same cast.
                pos_r = {int(rr): k for k, rr in enumerate(act)}
                for r, variants in chains.items():
                    for ch in variants:
                        seg_a.append(ch[:-1])
                        seg_b.append(ch[1:])
                        seg_m.append(
                            np.broadcast_to(mask_todo[r], (len(ch) - 1, mask_todo.shape[1]))
                        )
                        chain_rows.append((pos_r[r], ch))
            t = obstacles.ray_cast(
                np.concatenate(seg_a), np.concatenate(seg_b), np.concatenate(seg_m)
            )
            t_ext = t[: m * B].reshape(m, B)
            t_goal = t[m * B : 2 * m * B].reshape(m, B)
            reached = t_ext >= 1.0
            ext = targets - origins
            length = np.hypot(ext[..., 0], ext[..., 1])
            ok = reached & (t_goal >= 1.0)
            done = ok.any(axis=1)
            chain_cost = np.full(m, np.inf)
            at = 2 * m * B
            for k_row, ch in chain_rows:
                if (t[at : at + len(ch) - 1] >= 1.0).all():
                    d = np.diff(ch, axis=0)
                    c_len = np.hypot(d[:, 0], d[:, 1]).sum() - p.prefer_last
                    if c_len < chain_cost[k_row]:
                        chain_cost[k_row] = c_len
                        found_chain[int(act[k_row])] = ch
                at += len(ch) - 1
            done |= np.isfinite(chain_cost)
            if done.any():
                rows = np.flatnonzero(done)
                gd = gt[rows, None, :] - targets[rows]
                total = (
                    cost[act[rows]][np.arange(len(rows))[:, None], oi[rows]]
                    + length[rows]
                    + np.hypot(gd[..., 0], gd[..., 1])
                )
                if bonus is not None:
                    total = total - bonus[rows]
                masked = np.where(ok[rows], total, np.inf)
                best = masked.argmin(axis=1)
                tree_best = masked[np.arange(len(rows)), best]
                for k, rr in enumerate(rows):
                    if tree_best[k] <= chain_cost[rr]:
                        found_chain.pop(int(act[rr]), None)  # the new way is better
                        found_node[act[rr]] = oi[rr, best[k]]
                        found_via[act[rr]] = targets[rr, best[k]]
            # Grow the others: fixed steps along each free prefix (the target when reached).
            grow = ~done
            if not grow.any():
                act = act[grow]
                continue
            free_len = np.minimum(t_ext, 1.0) * length - p.clearance
            # A reached target always becomes a node (the last of the steps, however far).
            k = np.where(
                reached,
                np.minimum(np.ceil(length / step - 1e-9), p.max_steps + 1),
                np.clip(np.floor(free_len / step), 0, p.max_steps),
            ).astype(np.int64)
            k[done] = 0
            room = N - count[act]
            k = np.where(np.cumsum(k, axis=1) <= room[:, None], k, 0)
            kf = k.reshape(-1)
            total_new = int(kf.sum())
            if total_new:
                ray = np.repeat(np.arange(m * B), kf)
                row = ray // B
                first = np.cumsum(kf) - kf
                j = np.arange(total_new) - first[ray]
                off = (np.cumsum(k, axis=1) - k).reshape(-1)
                rr = act[row]
                slot = count[rr] + off[ray] + j
                lf = length.reshape(-1)
                dist = np.minimum((j + 1) * step, lf[ray])
                # The last node of a reached ray is its target.
                last = (j == kf[ray] - 1) & reached.reshape(-1)[ray]
                dist[last] = lf[ray][last]
                scale = dist / np.maximum(lf[ray], 1e-12)
                ef = ext.reshape(-1, 2)
                nx[rr, slot] = flat_o[ray, 0] + ef[ray, 0] * scale
                ny[rr, slot] = flat_o[ray, 1] + ef[ray, 1] * scale
                of = oi.reshape(-1)
                parent[rr, slot] = np.where(j == 0, of[ray], slot - 1)
                cost[rr, slot] = cost[rr, of[ray]] + dist
                count[act] += k.sum(axis=1)
            act = act[grow]
            # A tree that has not grown in two rounds is boxed in: stop spending rounds on it.
            if rounds[act].min(initial=0) >= 2:
                act = act[count[act] > 1]

        # ----- paths ------------------------------------------------------------------------
        paths = []
        reached_goal = found_node >= 0
        reached_goal |= np.isin(np.arange(m0), list(found_chain))
        for r in range(m0):
            if r in found_chain:
                paths.append(found_chain[r].copy())
            elif reached_goal[r]:
                chain = _ancestors(parent[r], int(found_node[r]))
                pts = [np.stack([nx[r, chain], ny[r, chain]], axis=1)]
                if np.hypot(*(found_via[r] - g_todo[r])) > 1e-9:
                    pts.append(found_via[r][None])
                pts.append(g_todo[r][None])
                paths.append(np.concatenate(pts))
            else:
                c = count[r]
                best = int(
                    np.argmin((nx[r, :c] - g_todo[r, 0]) ** 2 + (ny[r, :c] - g_todo[r, 1]) ** 2)
                )
                chain = _ancestors(parent[r], best)
                paths.append(np.stack([nx[r, chain], ny[r, chain]], axis=1))
        raw = [len(q) for q in paths]
        if p.smooth:
            paths = shortcut_many(paths, obstacles, mask_todo)
        for r, i in enumerate(todo):
            cache = caches[i]
            if cache is not None and use_wp:
                if reached_goal[r]:
                    corners = paths[r][1:-1]
                    cache.write(corners, rng)
                    cache.recent = _pulled_in(paths[r], p.pull_in)
                    cache.corners = corners.copy()
                else:
                    cache.recent = np.zeros((0, 2))
                    cache.corners = np.zeros((0, 2))
                    if rng.random() < p.p_cache_failed:
                        cache.write(paths[r][1:], rng)
                    else:
                        # CMDragons: a failed plan overwrites one random slot with a random state.
                        cache.write(lo + span * rng.random(2), rng)
            results[i] = PlanResult(
                paths[r],
                goals[i],
                bool(reached_goal[r]),
                False,
                bool(goal_moved[i]),
                nodes=int(count[r]),
                rounds=int(rounds[r]),
                debug={"raw_vertices": raw[r]},
            )
        return results  # type: ignore[return-value]


def _ancestors(parent: np.ndarray, i: int) -> np.ndarray:
    chain = []
    while i >= 0:
        chain.append(i)
        i = int(parent[i])
    return np.array(chain[::-1], dtype=np.int64)


def _drop_collinear(path: np.ndarray) -> np.ndarray:
    """Drop vertices where the path goes straight on (runs of fixed-step nodes)."""
    if len(path) <= 2:
        return path
    d = np.diff(path, axis=0)
    cr = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    keep = np.ones(len(path), dtype=bool)
    keep[1:-1] = np.abs(cr) > 1e-9
    return path[keep]


def shortcut_many(
    paths: list[np.ndarray], obstacles: ObstacleSet, masks: np.ndarray
) -> list[np.ndarray]:
    """Greedy shortcut smoothing of several paths: from each vertex, jump to the farthest later
    vertex in sight. Each jump of all paths together is one ray cast.

    The first and last vertices of a path are known not to see each other (that is why it was
    planned), so a three-vertex path is already as short as shortcuts make it.
    """
    paths = [_drop_collinear(q) if len(q) > 3 else q for q in paths]
    out = [list(q) if len(q) <= 3 else [q[0]] for q in paths]
    cur = [0] * len(paths)
    live = [r for r, q in enumerate(paths) if len(q) > 3]
    while live:
        a, b, mk, owner = [], [], [], []
        for r in live:
            later = paths[r][cur[r] + 1 :]
            a.append(np.broadcast_to(paths[r][cur[r]], later.shape))
            b.append(later)
            mk.append(np.broadcast_to(masks[r], (len(later), masks.shape[1])))
            owner.append(len(later))
        t = obstacles.ray_cast(np.concatenate(a), np.concatenate(b), np.concatenate(mk))
        nxt = []
        pos = 0
        for r, cnt in zip(live, owner, strict=True):
            free = np.flatnonzero(t[pos : pos + cnt] >= 1.0)
            pos += cnt
            # The next vertex is always in sight (a tree edge); guard anyway.
            j = cur[r] + 1 + (int(free[-1]) if len(free) else 0)
            out[r].append(paths[r][j])
            cur[r] = j
            if j < len(paths[r]) - 1:
                nxt.append(r)
        live = nxt
    return [np.array(o) for o in out]


def _chain_variants(chain: np.ndarray, tries: int) -> list[np.ndarray]:
    """The chain, the chain without each one of its corners, and copies with the odd (or the
    even) corners pulled toward the line through their neighbours by 1/(tries+1) ...
    tries/(tries+1) of the way; the shortest free one is kept, so replanning every frame keeps
    shortening a multi-corner path. Neighbouring corners never move together (a leg between two
    moved corners could cut through what both were avoiding)."""
    u, v, w = chain[:-2], chain[1:-1], chain[2:]
    uw = w - u
    den = np.maximum((uw * uw).sum(axis=1), 1e-12)
    proj = u + (((v - u) * uw).sum(axis=1) / den)[:, None] * uw
    out = [chain]
    out += [np.delete(chain, i, axis=0) for i in range(1, len(chain) - 1)]
    for parity in (0, 1):
        sel = np.arange(len(v)) % 2 == parity
        for k in range(1, tries + 1):
            c = chain.copy()
            c[1:-1][sel] = v[sel] + (k / (tries + 1)) * (proj[sel] - v[sel])
            out.append(c)
    return out


def _pulled_in(path: np.ndarray, tries: int) -> np.ndarray:
    """Each interior vertex, then points from it toward the line through its neighbours.

    For vertex v between u and w the points lie at fractions 1/(tries+1) ... tries/(tries+1) of
    the way from v to its projection on the line uw, the tightest last. Returned in the order
    the planner tries them: for each vertex, tightest first.
    """
    if len(path) < 3:
        return np.zeros((0, 2))
    u, v, w = path[:-2], path[1:-1], path[2:]
    uw = w - u
    den = np.maximum((uw * uw).sum(axis=1), 1e-12)
    proj = u + (((v - u) * uw).sum(axis=1) / den)[:, None] * uw
    fr = np.arange(tries, -1, -1, dtype=np.float64) / (tries + 1)  # tightest first, v last
    return (v[:, None, :] + fr[None, :, None] * (proj - v)[:, None, :]).reshape(-1, 2)
