"""ERRT path planning (Bruce & Veloso, "Real-time randomized path planning for robot navigation",
IROS 2002), with its rounds compiled by numba, and the plain RRT it is compared with.

What ERRT adds to an RRT, as CMDragons' planner does it (algorithms.md 2.1):
- goal bias: with probability `p_goal` an extension heads for the goal (from the tree node
  nearest to it);
- a waypoint cache: with probability `p_waypoint` it heads for a point of an earlier solution, so
  that replanning every frame finds last frame's way around the obstacles again at once;
- otherwise it heads for a uniform random state in the planning bounds.

Each extension advances in fixed steps of `step` from the tree node nearest its target, until it
reaches the target, touches an obstacle or has made `max_steps` steps (EXTEND repeated, as in
RRT-Connect's CONNECT); every step's end becomes a node, and a reached target always does.
The planner runs `batch` extensions per round, and `plan_many` runs the rounds of several robots
in lockstep: the random numbers of a round are drawn in NumPy (so a plan's random stream does not
depend on how it is computed), and one compiled call (`_errt_round`) picks every target, finds
its nearest node, casts the extension and, when the target was reached, its straight line to the
goal (`obstacles.ray_t`, with each robot's obstacle mask), and grows the trees. A robot's plan is
done when one of its extensions reaches a target that sees the goal (the goal itself included),
the cheapest such way winning. The path is then shortcut-smoothed (from each vertex, jump to the
farthest vertex in sight), and its corners go into the cache.

Replanning every frame: the first round of a plan tries the last solution first: its corners and
points pulled from them toward the straight line through their neighbours (one-corner paths), or
its whole corner chain and pulled-in and corner-dropped variants of it (longer paths), with a
bonus (`prefer_last`) so that a marginally shorter new way does not make the robot switch sides
of an obstacle. A plan that still holds is found at once, and the path tightens around the
obstacles from frame to frame.

A robot that starts inside an obstacle may leave it (the ray cast lets a segment out of the
obstacle that contains its origin when it heads outward); a goal inside an obstacle is moved to the
nearest free point (plus `goal_clearance`) first. A goal that cannot be reached within
`max_rounds` gives the path to the tree node nearest to it. Everything random comes from the
`numpy.random.Generator` passed in, so a plan is reproducible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

from smallsize.navigation.obstacles import ObstacleSet, ray_t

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
    # Extensions tried together in one (compiled) round.
    batch: int = 12
    # Rounds before giving up (a partial path toward the goal is returned then): bounds the
    # worst case, some 10-50 us a round; more rounds hardly ever succeed where 5 failed.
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
    rounds: int = 0  # extension rounds run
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
        mask_todo = np.ascontiguousarray(masks[todo], dtype=np.bool_)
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
        # The last solutions: their points (tried first) and chains (re-checked whole).
        recent_pts = np.zeros((m0, B, 2))
        n_recent = np.zeros(m0, dtype=np.int64)
        chains = {}  # row -> the last solution's chain start, corners..., goal (2+ corners)
        if use_wp:
            for r, i in enumerate(todo):
                c = caches[i]
                if c is None:
                    continue
                pts = c.recent[:B]
                recent_pts[r, : len(pts)] = pts
                n_recent[r] = len(pts)
                if len(c.corners) >= 2:
                    ch = np.concatenate([starts[i][None], c.corners, goals[i][None]])
                    chains[r] = _chain_variants(ch, p.pull_in)
        found_chain: dict[int, np.ndarray] = {}
        circles, boxes, planes = obstacles.circles, obstacles.boxes, obstacles.halfplanes
        no_pick = np.zeros((0, 0))
        for it in range(p.max_rounds):
            m = len(act)
            if m == 0:
                break
            rounds[act] += 1
            u = rng.random((m, B))
            unif = rng.random((m, B, 2))
            pick = no_pick
            if use_wp:
                is_wp = (u >= p.p_goal) & (u < p.p_goal + p.p_waypoint)
                if (is_wp & (wp_count[act] > 0)[:, None]).any():
                    pick = rng.random((m, B))
            chain_cost = np.full(m, np.inf)
            if it == 0 and chains:
                # The last solution's whole chain, re-checked: its variants in one cast.
                chain_cost = _check_chains(chains, obstacles, mask_todo, p.prefer_last, found_chain)
            done, tree_won = _errt_round(
                act,
                u,
                unif,
                pick,
                wp_pts,
                wp_count,
                g_todo,
                recent_pts,
                n_recent,
                it == 0,
                p.prefer_last,
                chain_cost,
                nx,
                ny,
                parent,
                cost,
                count,
                found_node,
                found_via,
                mask_todo,
                circles,
                boxes,
                planes,
                obstacles.escape_cos,
                p.p_goal,
                p.p_goal + p.p_waypoint,
                lo[0],
                lo[1],
                span[0],
                span[1],
                step,
                p.max_steps,
                p.clearance,
            )
            for q in np.flatnonzero(tree_won):
                found_chain.pop(int(act[q]), None)  # the new way is better
            # (Rows are not dropped for not growing: a tree boxed in for two rounds may still
            # find a gap in the next ones.)
            act = act[~done]

        # ----- paths ------------------------------------------------------------------------
        paths = []
        reached_goal = found_node >= 0
        reached_goal[list(found_chain)] = True
        for r in range(m0):
            if r in found_chain:
                paths.append(found_chain[r].copy())
            elif reached_goal[r]:
                pts = [_tree_path(parent[r], nx[r], ny[r], int(found_node[r]))]
                if np.hypot(*(found_via[r] - g_todo[r])) > 1e-9:
                    pts.append(found_via[r][None])
                pts.append(g_todo[r][None])
                paths.append(np.concatenate(pts))
            else:
                c = count[r]
                best = int(
                    np.argmin((nx[r, :c] - g_todo[r, 0]) ** 2 + (ny[r, :c] - g_todo[r, 1]) ** 2)
                )
                paths.append(_tree_path(parent[r], nx[r], ny[r], best))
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


def _check_chains(chains, obstacles, masks, prefer_last, found_chain) -> np.ndarray:
    """The first round's re-check of the last solutions' chains (row -> variants), in one cast:
    (rows,) the length (less `prefer_last`) of each row's shortest free variant (inf: none);
    that variant goes into found_chain[row]."""
    a, b, rows, spans = [], [], [], []
    for r, variants in chains.items():
        for ch in variants:
            a.append(ch[:-1])
            b.append(ch[1:])
            rows.append(np.full(len(ch) - 1, r, dtype=np.int64))
            spans.append((r, ch))
    t = obstacles.ray_cast_rows(np.concatenate(a), np.concatenate(b), masks, np.concatenate(rows))
    chain_cost = np.full(len(masks), np.inf)
    at = 0
    for r, ch in spans:
        if (t[at : at + len(ch) - 1] >= 1.0).all():
            d = np.diff(ch, axis=0)
            c_len = np.hypot(d[:, 0], d[:, 1]).sum() - prefer_last
            if c_len < chain_cost[r]:
                chain_cost[r] = c_len
                found_chain[r] = ch
        at += len(ch) - 1
    return chain_cost


@numba.njit(cache=True)
def _errt_round(
    act,
    u,
    unif,
    pick,
    wp_pts,
    wp_count,
    goals,
    recent,
    n_recent,
    first,
    bonus,
    chain_cost,
    nx,
    ny,
    parent,
    cost,
    count,
    found_node,
    found_via,
    masks,
    circles,
    boxes,
    planes,
    esc,
    p_goal,
    p_goal_wp,
    lo_x,
    lo_y,
    span_x,
    span_y,
    step,
    max_steps,
    clearance,
):
    """One round of `batch` extensions for each tree row in act, grown in place.

    Per row: choose the targets from the round's random numbers (u picks goal / cached
    waypoint / uniform state; `pick` (empty: no waypoint this round) which waypoint), the row's
    recent points first in the first round (their ways `bonus` cheaper); extend from each
    target's nearest node; a free extension whose target sees the goal ends the row's search
    (the cheapest such way, or the row's chain of cost chain_cost when that is cheaper). Returns
    (done (m,), tree_won (m,): the tree's way was taken, found_node / found_via set). The other
    rows grow fixed steps along each extension's free prefix (the target itself when reached).
    """
    m, B = u.shape
    N = nx.shape[1]
    done = np.zeros(m, dtype=np.bool_)
    tree_won = np.zeros(m, dtype=np.bool_)
    tx, ty = np.empty(B), np.empty(B)
    oi = np.empty(B, dtype=np.int64)
    t_ext, length = np.empty(B), np.empty(B)
    ok = np.empty(B, dtype=np.bool_)
    for q in range(m):
        r = act[q]
        mk = masks[r]
        gx, gy = goals[r, 0], goals[r, 1]
        c = count[r]
        any_ok = False
        for b in range(B):
            x, y = lo_x + span_x * unif[q, b, 0], lo_y + span_y * unif[q, b, 1]
            if u[q, b] < p_goal:
                x, y = gx, gy
            elif pick.shape[0] and u[q, b] < p_goal_wp and wp_count[r] > 0:
                w = int(pick[q, b] * wp_count[r])
                x, y = wp_pts[r, w, 0], wp_pts[r, w, 1]
            if first and b < n_recent[r]:
                x, y = recent[r, b, 0], recent[r, b, 1]
            tx[b], ty[b] = x, y
            best, bj = math.inf, 0
            for j in range(c):
                dx, dy = x - nx[r, j], y - ny[r, j]
                d2 = dx * dx + dy * dy
                if d2 < best:
                    best, bj = d2, j
            oi[b] = bj
            ox, oy = nx[r, bj], ny[r, bj]
            t_ext[b] = ray_t(ox, oy, x, y, mk, circles, boxes, planes, esc)
            length[b] = math.hypot(x - ox, y - oy)
            # The target's line to the goal matters only when the target was reached.
            ok[b] = t_ext[b] >= 1.0 and ray_t(x, y, gx, gy, mk, circles, boxes, planes, esc) >= 1.0
            any_ok |= ok[b]
        if any_ok or math.isfinite(chain_cost[q]):
            best, bb = math.inf, -1
            for b in range(B):
                if ok[b]:
                    total = cost[r, oi[b]] + length[b] + math.hypot(gx - tx[b], gy - ty[b])
                    if first and b < n_recent[r]:
                        total -= bonus
                    if total < best:
                        best, bb = total, b
            if bb >= 0 and best <= chain_cost[q]:
                tree_won[q] = True
                found_node[r] = oi[bb]
                found_via[r, 0], found_via[r, 1] = tx[bb], ty[bb]
            done[q] = True
            continue
        # Grow: fixed steps along each free prefix; a reached target always becomes a node
        # (the last of the steps, however far). Extensions that would overflow the tree add none.
        room = N - c
        planned = 0
        off = 0
        for b in range(B):
            reached = t_ext[b] >= 1.0
            L = length[b]
            if reached:
                k = int(min(math.ceil(L / step - 1e-9), max_steps + 1))
            else:
                free_len = min(t_ext[b], 1.0) * L - clearance
                k = int(min(max(math.floor(free_len / step), 0.0), max_steps))
            planned += k
            if planned > room:
                k = 0
            o = oi[b]
            ox, oy = nx[r, o], ny[r, o]
            ex, ey = tx[b] - ox, ty[b] - oy
            for j in range(k):
                slot = c + off + j
                dist = L if (reached and j == k - 1) else min((j + 1) * step, L)
                scale = dist / max(L, 1e-12)
                nx[r, slot] = ox + ex * scale
                ny[r, slot] = oy + ey * scale
                parent[r, slot] = o if j == 0 else slot - 1
                cost[r, slot] = cost[r, o] + dist
            off += k
        count[r] = c + off
    return done, tree_won


@numba.njit(cache=True)
def _tree_path(parent, nx, ny, node):
    """(k, 2) the tree's path from its root to `node` (one row of the planner's tree arrays)."""
    k, i = 0, node
    while i >= 0:
        k += 1
        i = parent[i]
    out = np.empty((k, 2))
    i = node
    for j in range(k - 1, -1, -1):
        out[j, 0], out[j, 1] = nx[i], ny[i]
        i = parent[i]
    return out


@numba.njit(cache=True)
def _smooth(path, m, circles, boxes, planes, esc):
    """One path, shortcut: vertices where it goes straight on (runs of fixed-step nodes) are
    dropped, then from each vertex it jumps to the farthest later vertex in sight (mask row m).

    The first and last vertices are known not to see each other (that is why it was planned),
    so a path of three vertices or fewer is already as short as shortcuts make it.
    """
    n = path.shape[0]
    if n <= 3:
        return path.copy()
    q = np.empty((n, 2))
    q[0] = path[0]
    k = 1
    for i in range(1, n - 1):
        d0x, d0y = path[i, 0] - path[i - 1, 0], path[i, 1] - path[i - 1, 1]
        d1x, d1y = path[i + 1, 0] - path[i, 0], path[i + 1, 1] - path[i, 1]
        if abs(d0x * d1y - d0y * d1x) > 1e-9:
            q[k] = path[i]
            k += 1
    q[k] = path[n - 1]
    k += 1
    if k <= 3:
        return q[:k].copy()
    out = np.empty((k, 2))
    out[0] = q[0]
    o, cur = 1, 0
    while cur < k - 1:
        j = cur + 1  # the next vertex is always in sight (a tree edge); the guard anyway
        for far in range(k - 1, cur, -1):
            if (
                ray_t(q[cur, 0], q[cur, 1], q[far, 0], q[far, 1], m, circles, boxes, planes, esc)
                >= 1.0
            ):
                j = far
                break
        out[o] = q[j]
        o += 1
        cur = j
    return out[:o].copy()


def shortcut_many(
    paths: list[np.ndarray], obstacles: ObstacleSet, masks: np.ndarray
) -> list[np.ndarray]:
    """Greedy shortcut smoothing of several paths (see `_smooth`), path r under mask row r."""
    args = (obstacles.circles, obstacles.boxes, obstacles.halfplanes, obstacles.escape_cos)
    return [
        _smooth(np.ascontiguousarray(q, dtype=np.float64), masks[r], *args)
        for r, q in enumerate(paths)
    ]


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


@numba.njit(cache=True)
def _pulled_in(path, tries):
    """Each interior vertex, then points from it toward the line through its neighbours.

    For vertex v between u and w the points lie at fractions 1/(tries+1) ... tries/(tries+1) of
    the way from v to its projection on the line uw, the tightest last. Returned in the order
    the planner tries them: for each vertex, tightest first.
    """
    n = path.shape[0]
    if n < 3:
        return np.zeros((0, 2))
    out = np.empty(((n - 2) * (tries + 1), 2))
    k = 0
    for i in range(1, n - 1):
        ux, uy = path[i - 1, 0], path[i - 1, 1]
        vx, vy = path[i, 0], path[i, 1]
        wx, wy = path[i + 1, 0] - ux, path[i + 1, 1] - uy
        s = ((vx - ux) * wx + (vy - uy) * wy) / max(wx * wx + wy * wy, 1e-12)
        px, py = ux + s * wx, uy + s * wy  # v's projection on the line uw
        for j in range(tries, -1, -1):  # tightest first, v last
            f = j / (tries + 1)
            out[k, 0], out[k, 1] = vx + f * (px - vx), vy + f * (py - vy)
            k += 1
    return out
