"""The NumPy implementations the compiled navigation kernels replaced, kept as references.

`ray_cast_ref` is `ObstacleSet.ray_cast`, `safety_search_ref` is `safety.safety_search`,
`PlannerRef` is `errt.Planner` and `next_velocity_ref` (with `_phases` and `_sync_alpha`) is
`motion.next_velocity`, `points_free_ref` and `nearest_free_ref` the ObstacleSet methods, as they
were before their inner loops were compiled with numba
(test_navigation_kernels.py compares). `FrameRef` is the navigator's per-frame obstacle build
(`navigator._Frame`) before it was made cheaper (test_navigation_frame.py compares).
"""

from __future__ import annotations

import math

import numpy as np

from smallsize.navigation import ObstacleSet
from smallsize.navigation.errt import (
    Planner,
    PlanResult,
    WaypointCache,
    _chain_variants,
)
from smallsize.navigation.navigator import (
    _BALL,
    _CIRCLE,
    _GOAL,
    _KEEP_IN,
    _KEEPOUT,
    _N_KINDS,
    _OWN_DA,
    _OWN_HALF,
    _PENALTY,
    _PLACE,
    _PLACE_BOX,
    _ROBOT,
    _THEIR_DA,
    Navigator,
    NavTarget,
)
from smallsize.navigation.obstacles import box_from_rect, stadium
from smallsize.navigation.rules import NavigationRules
from smallsize.navigation.safety import SafetyParams, SafetyResult, StaticObstacles
from smallsize.world.state import WorldState


def ray_cast_ref(obs: ObstacleSet, a, b, mask=None):
    c, bx, h = obs.circles, obs.boxes, obs.halfplanes
    C, R, H = len(c), len(bx), len(h)
    r2 = c[:, 2] * c[:, 2]
    half = np.concatenate([bx[:, 4], bx[:, 5]])
    Xd = np.empty((2, C + 2 * R + H))
    Xd[:, :C] = c[:, :2].T
    Xd[0, C : C + R] = bx[:, 2]
    Xd[1, C : C + R] = bx[:, 3]
    Xd[0, C + R : C + 2 * R] = -bx[:, 3]
    Xd[1, C + R : C + 2 * R] = bx[:, 2]
    Xd[:, C + 2 * R :] = h[:, :2].T
    Xa = Xd.copy()
    Xa[:, :C] *= -2.0
    Xa[:, C + 2 * R :] *= -1.0
    k = np.empty(C + 2 * R + H)
    k[:C] = c[:, 0] * c[:, 0] + c[:, 1] * c[:, 1] - r2
    k[C : C + R] = -(bx[:, 0] * bx[:, 2] + bx[:, 1] * bx[:, 3])
    k[C + R : C + 2 * R] = bx[:, 0] * bx[:, 3] - bx[:, 1] * bx[:, 2]
    k[C + 2 * R :] = h[:, 2]

    a = np.asarray(a, float).reshape(-1, 2)
    b = np.asarray(b, float).reshape(-1, 2)
    d = b - a
    ax, ay, dx, dy = a[:, 0], a[:, 1], d[:, 0], d[:, 1]
    dd = (dx * dx + dy * dy + 1e-18)[:, None]
    g0 = a @ Xa + k
    g1 = d @ Xd
    esc = obs.escape_cos
    ts = []
    if C:
        s = g1[:, :C] - (ax * dx + ay * dy)[:, None]
        c0 = g0[:, :C] + (ax * ax + ay * ay)[:, None]
        disc = s * s - dd * c0
        sq = np.sqrt(np.maximum(disc, 0.0))
        tc = np.maximum(s - sq, 0.0) / dd
        tc[(disc < 0.0) | (s + sq <= 0.0)] = np.inf
        inside = c0 < 0.0
        leaving = inside & (-s > esc * np.sqrt(np.maximum(c0 + r2, 0.0) * dd))
        tc[leaving] = np.inf
        ts.append(tc)
    if R:
        aw = g0[:, C : C + 2 * R]
        dw = g1[:, C : C + 2 * R]
        dw[dw == 0.0] = 1e-300
        t1 = (-half - aw) / dw
        t2 = (half - aw) / dw
        lo = np.minimum(t1, t2)
        hi = np.maximum(t1, t2)
        enter = np.maximum(lo[:, :R], lo[:, R:])
        leave = np.minimum(hi[:, :R], hi[:, R:])
        tb = np.maximum(enter, 0.0)
        tb[(enter > leave) | (leave < 0.0)] = np.inf
        inside = (enter < 0.0) & (leave > 0.0)
        gap = half - np.abs(aw)
        out = np.where(
            gap[:, :R] <= gap[:, R:],
            np.sign(aw[:, :R]) * dw[:, :R],
            np.sign(aw[:, R:]) * dw[:, R:],
        )
        tb[inside & (out > esc * np.sqrt(dd))] = np.inf
        ts.append(tb)
    if H:
        slack = g0[:, C + 2 * R :]
        nd = g1[:, C + 2 * R :]
        rate = nd / np.maximum(slack, 1e-12)
        th = 1.0 / np.maximum(rate, 1e-300)
        outside = slack < -1e-9
        th[outside] = 0.0
        th[outside & (-nd > esc * np.sqrt(dd))] = np.inf
        ts.append(th)
    if not ts:
        return np.full(len(a), np.inf)
    t_all = np.concatenate(ts, axis=1)
    if mask is not None:
        t_all[~mask] = np.inf
    return t_all.min(axis=1)


def _trajectories(p, v, c, brake, dt, times):
    """Positions at `times` for commands c (N, 2): frame ramp, brake to rest, stand.

    Returns (X, Y, t_stop): (N, K) coordinates and (N,) the time each robot comes to rest.
    """
    t1 = np.minimum(times, dt)  # (K,) time spent in the frame's ramp
    t1h = 0.5 * t1 * t1 / dt
    speed = np.hypot(c[:, 0], c[:, 1])
    tb = speed / brake  # braking duration
    tau = np.clip(times[None, :] - dt, 0.0, tb[:, None])  # (N, K) time spent braking
    brake_term = tau - (0.5 * brake / np.maximum(speed, 1e-12))[:, None] * tau * tau
    # x(t) = p + v t1 + (c - v) t1^2 / (2 dt) + c_hat * (|c| tau - b tau^2 / 2)
    X = p[:, 0:1] + v[:, 0:1] * t1 + (c[:, 0:1] - v[:, 0:1]) * t1h + c[:, 0:1] * brake_term
    Y = p[:, 1:2] + v[:, 1:2] * t1 + (c[:, 1:2] - v[:, 1:2]) * t1h + c[:, 1:2] * brake_term
    return X, Y, dt + tb


def _closest(rx: np.ndarray, ry: np.ndarray) -> np.ndarray:
    """Closest approach to 0 of piecewise-linear relative motion, per row: (P, K) -> (P,)."""
    x0, y0 = rx[:, :-1], ry[:, :-1]
    ex, ey = rx[:, 1:] - x0, ry[:, 1:] - y0
    s = -(x0 * ex + y0 * ey) / np.maximum(ex * ex + ey * ey, 1e-18)
    np.clip(s, 0.0, 1.0, out=s)
    qx = x0 + s * ex
    qy = y0 + s * ey
    return np.sqrt((qx * qx + qy * qy).min(axis=1))


def _closest_live(rx, ry, live):
    """As `_closest`, only over the pieces where live (P, K-1) is True."""
    x0, y0 = rx[:, :-1], ry[:, :-1]
    ex, ey = rx[:, 1:] - x0, ry[:, 1:] - y0
    s = -(x0 * ex + y0 * ey) / np.maximum(ex * ex + ey * ey, 1e-18)
    np.clip(s, 0.0, 1.0, out=s)
    qx = x0 + s * ex
    qy = y0 + s * ey
    d2 = qx * qx + qy * qy
    d2[~live] = np.inf
    return np.sqrt(d2.min(axis=1))


def _static_clearance(X, Y, static: StaticObstacles | None, start_ok: np.ndarray):
    """(N,) smallest distance (m, negative = violation) of each trajectory to walls and goals.

    Robots already outside the allowed region at t = 0 (start_ok False) are not held to it: they
    cannot be, and driving back in is what the planner does.
    """
    if static is None:
        return np.full(len(X), np.inf)
    x0, x1, y0, y1 = static.keep_in
    gap = np.minimum(
        np.minimum(X.min(axis=1) - x0, x1 - X.max(axis=1)),
        np.minimum(Y.min(axis=1) - y0, y1 - Y.max(axis=1)),
    )
    b = static.boxes
    if len(b):
        # Only trajectories whose bounding box meets a box need the exact test.
        xlo, xhi, ylo, yhi = X.min(axis=1), X.max(axis=1), Y.min(axis=1), Y.max(axis=1)
        near = (
            (xlo[:, None] <= b[:, 1])
            & (xhi[:, None] >= b[:, 0])
            & (ylo[:, None] <= b[:, 3])
            & (yhi[:, None] >= b[:, 2])
        )
        for i, k in zip(*np.nonzero(near), strict=True):
            dx = np.minimum(X[i] - b[k, 0], b[k, 1] - X[i])
            dy = np.minimum(Y[i] - b[k, 2], b[k, 3] - Y[i])
            depth = np.minimum(dx, dy).max()
            if depth > 0.0:
                gap[i] = min(gap[i], -depth)
    return np.where(start_ok, gap, np.inf)


def safety_search_ref(
    pos: np.ndarray,
    vel: np.ndarray,
    desired: np.ndarray,
    accel: np.ndarray,
    brake: np.ndarray,
    v_max: np.ndarray,
    radius: np.ndarray,
    order: np.ndarray,
    others_pos: np.ndarray,
    others_vel: np.ndarray,
    others_radius: np.ndarray,
    static: StaticObstacles | None,
    dt: float,
    rng: np.random.Generator,
    params: SafetyParams | None = None,
) -> SafetyResult:
    """Safe next-frame velocity commands for our n robots (all arrays in the world frame, SI).

    pos, vel, desired: (n, 2). accel, brake, v_max, radius: (n,) each robot's limits (brake is the
    full limit; `brake_fraction` of it is assumed). order: robot indices, highest priority first.
    others_*: (m, ...) robots predicted at constant velocity (opponents, robots not driven now).
    """
    prm = params or SafetyParams()
    n = len(pos)
    pos = np.asarray(pos, dtype=np.float64).reshape(n, 2)
    vel = np.asarray(vel, dtype=np.float64).reshape(n, 2)
    desired = np.asarray(desired, dtype=np.float64).reshape(n, 2).copy()
    if n == 0:
        z = np.zeros(0, dtype=bool)
        return SafetyResult(desired, z, z, np.zeros(0))
    opos = np.asarray(others_pos, dtype=np.float64).reshape(-1, 2)
    ovel = np.asarray(others_vel, dtype=np.float64).reshape(-1, 2)
    orad = np.asarray(others_radius, dtype=np.float64).reshape(-1)
    accel = np.asarray(accel, dtype=np.float64).reshape(n)
    b = np.asarray(brake, dtype=np.float64).reshape(n) * prm.brake_fraction
    v_max = np.asarray(v_max, dtype=np.float64).reshape(n)
    radius = np.asarray(radius, dtype=np.float64).reshape(n)
    speed_now = np.hypot(vel[:, 0], vel[:, 1])
    speed_des = np.hypot(desired[:, 0], desired[:, 1])
    # How far each robot can get before it stands, whatever it is commanded (pair prefilter).
    top = np.maximum(np.maximum(speed_now, speed_des), np.minimum(speed_now + accel * dt, v_max))
    reach = top * dt + top * top / (2.0 * b) + 1e-3
    # The time grid: 0, the end of the ramp, then every sample_dt until the slowest stop.
    horizon = float(np.max(top / b)) + prm.sample_dt
    times = np.concatenate(
        [[0.0], dt + prm.sample_dt * np.arange(int(horizon / prm.sample_dt) + 2)]
    )
    live_t = times[:-1]  # start time of each linear piece
    start_ok = np.ones(n, dtype=bool)
    if static is not None:
        start_ok = _static_clearance(pos[:, 0:1], pos[:, 1:2], static, start_ok) >= 0.0

    # Opponents near enough to matter, for each of our robots; the same for our pairs.
    if len(opos):
        odist = np.hypot(pos[:, 0:1] - opos[:, 0], pos[:, 1:2] - opos[:, 1])  # (n, m)
        oreach = np.hypot(ovel[:, 0], ovel[:, 1]) * times[-1]
        near_o = odist < (reach[:, None] + oreach[None, :] + radius[:, None] + orad + prm.margin)
        OX = opos[:, 0:1] + ovel[:, 0:1] * times
        OY = opos[:, 1:2] + ovel[:, 1:2] * times
    else:
        near_o = np.zeros((n, 0), dtype=bool)
        OX = OY = np.zeros((0, len(times)))
    pdist = np.hypot(pos[:, 0:1] - pos[:, 0], pos[:, 1:2] - pos[:, 1])
    near_p = pdist < (reach[:, None] + reach[None, :] + radius[:, None] + radius + prm.margin)
    np.fill_diagonal(near_p, False)

    def clearance(X, Y, t_stop, me, CX, CY):
        """(N,) smallest gap beyond the margin of robot `me`'s candidate trajectories (N, K),
        against our other robots' current trajectories CX, CY (n, K) and the opponents."""
        gap = _static_clearance(X, Y, static, np.full(len(X), start_ok[me]))
        N = len(X)
        mates = np.flatnonzero(near_p[me])
        if len(mates):
            d = _closest(
                (X[:, None, :] - CX[mates][None]).reshape(-1, len(times)),
                (Y[:, None, :] - CY[mates][None]).reshape(-1, len(times)),
            ).reshape(N, len(mates))
            gap = np.minimum(gap, (d - (radius[mates] + radius[me] + prm.margin)).min(axis=1))
        opp = np.flatnonzero(near_o[me])
        if len(opp):
            live = np.repeat(live_t[None, :] <= t_stop[:, None], len(opp), axis=0)
            d = _closest_live(
                (X[:, None, :] - OX[opp][None]).reshape(-1, len(times)),
                (Y[:, None, :] - OY[opp][None]).reshape(-1, len(times)),
                live,
            ).reshape(N, len(opp))
            gap = np.minimum(gap, (d - (orad[opp] + radius[me] + prm.margin)).min(axis=1))
        return gap

    # One check for the whole team: are the desired commands safe together?
    X, Y, t_stop = _trajectories(pos, vel, desired, b, dt, times)
    solo = _static_clearance(X, Y, static, start_ok)  # walls and opponents: not teammates
    ii, jj = np.nonzero(near_o)
    if len(ii):
        live = live_t[None, :] <= t_stop[ii, None]
        d = _closest_live(X[ii] - OX[jj], Y[ii] - OY[jj], live)
        np.minimum.at(solo, ii, d - (radius[ii] + orad[jj] + prm.margin))
    gaps = solo.copy()
    gap_dd = np.full((n, n), np.inf)  # desired vs desired, for teammates within reach
    ii, jj = np.nonzero(np.triu(near_p))
    if len(ii):
        d = _closest(X[ii] - X[jj], Y[ii] - Y[jj]) - (radius[ii] + radius[jj] + prm.margin)
        gap_dd[ii, jj] = gap_dd[jj, ii] = d
        np.minimum.at(gaps, ii, d)
        np.minimum.at(gaps, jj, d)
    changed = np.zeros(n, dtype=bool)
    unsafe = np.zeros(n, dtype=bool)
    if np.all(gaps >= 0.0):
        return SafetyResult(desired, changed, unsafe, gaps)

    # Sequential search in priority order. A robot with no teammate within reach that was safe
    # in the team check keeps its command (it meets no teammate whatever they do); every other
    # robot is checked against the robots before it with their final commands and the robots
    # after it braking (what their own turn can always fall back to).
    stop_cmd = vel - (np.minimum(speed_now, b * dt) / np.maximum(speed_now, 1e-12))[:, None] * vel
    check = (gaps < 0.0) | near_p.any(axis=1)
    final = np.where(check[:, None], stop_cmd, desired)
    CX, CY = X.copy(), Y.copy()
    BX, BY, _ = _trajectories(pos[check], vel[check], stop_cmd[check], b[check], dt, times)
    CX[check], CY[check] = BX, BY
    # Desired vs braking for every ordered pair within reach, in one call: at a robot's turn
    # its teammates are either still braking (this table), processed and unchanged (the team
    # check's table), or changed, and only then is an explicit check needed.
    gap_db = np.full((n, n), np.inf)
    ii, jj = np.nonzero(near_p & check[None, :])
    if len(ii):
        gap_db[ii, jj] = _closest(X[ii] - CX[jj], Y[ii] - CY[jj]) - (
            radius[ii] + radius[jj] + prm.margin
        )
    out_gap = gaps.copy()
    done = np.zeros(n, dtype=bool)
    for i in (int(k) for k in order if check[k]):
        row = slice(i, i + 1)
        mates = near_p[i]
        if solo[i] >= 0.0 and not (mates & done & changed).any():
            # Teammates braking or keeping their desired commands: the tables answer.
            g0 = min(
                solo[i],
                float(np.min(np.where(done, gap_dd[i], gap_db[i])[mates], initial=np.inf)),
            )
        else:
            Xi, Yi, ts = _trajectories(pos[row], vel[row], desired[row], b[row], dt, times)
            g0 = float(clearance(Xi, Yi, ts, i, CX, CY)[0])
        if g0 >= 0.0:
            choice, gi = desired[i], g0
        else:
            # Candidates: random reachable velocities, braking, coasting.
            k = prm.candidates
            ang = rng.random(k) * (2.0 * np.pi)
            rad = np.sqrt(rng.random(k)) * (accel[i] * dt)
            cand = np.empty((k + 2, 2))
            cand[:k, 0] = vel[i, 0] + rad * np.cos(ang)
            cand[:k, 1] = vel[i, 1] + rad * np.sin(ang)
            cand[k] = stop_cmd[i]
            cand[k + 1] = vel[i]
            sp = np.hypot(cand[:, 0], cand[:, 1])
            over = sp > v_max[i]
            cand[over] *= (v_max[i] / sp[over])[:, None]
            m = len(cand)
            Xc, Yc, tsc = _trajectories(
                np.broadcast_to(pos[i], (m, 2)),
                np.broadcast_to(vel[i], (m, 2)),
                cand,
                np.full(m, b[i]),
                dt,
                times,
            )
            gc = clearance(Xc, Yc, tsc, i, CX, CY)
            ok = gc >= 0.0
            changed[i] = True
            if ok.any():
                dv = cand - desired[i]
                j = int(np.argmin(np.where(ok, (dv * dv).sum(axis=1), np.inf)))
            else:
                j = int(np.argmax(gc))
                unsafe[i] = True
            choice, gi = cand[j], gc[j]
        final[i] = choice
        out_gap[i] = gi
        done[i] = True
        if changed[i] or check[i]:
            Xi, Yi, _ = _trajectories(pos[row], vel[row], final[row], b[row], dt, times)
            CX[i], CY[i] = Xi[0], Yi[0]
    return SafetyResult(final, changed, unsafe, out_gap)


# ----- the ERRT planner (errt.py before numba) -------------------------------------------------


class PlannerRef(Planner):
    """`errt.Planner` with the NumPy plan_many it had before its rounds were compiled."""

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
            t = ray_cast_ref(
                obstacles,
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
                direct[gm] = ray_cast_ref(obstacles, starts[gm], goals[gm], masks[gm]) >= 1.0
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
            t = ray_cast_ref(
                obstacles, np.concatenate(seg_a), np.concatenate(seg_b), np.concatenate(seg_m)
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
            paths = shortcut_many_ref(paths, obstacles, mask_todo)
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


def _drop_collinear(path: np.ndarray) -> np.ndarray:
    """Drop vertices where the path goes straight on (runs of fixed-step nodes)."""
    if len(path) <= 2:
        return path
    d = np.diff(path, axis=0)
    cr = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    keep = np.ones(len(path), dtype=bool)
    keep[1:-1] = np.abs(cr) > 1e-9
    return path[keep]


def shortcut_many_ref(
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
        t = ray_cast_ref(obstacles, np.concatenate(a), np.concatenate(b), np.concatenate(mk))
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


# ----- motion profiles (motion.py before numba) -----------------------------------------------


def _rest_to_rest(x: float, v_max: float, a: float) -> list[tuple[float, float]]:
    """Phases from rest to rest over x >= 0."""
    if x <= 0.0:
        return []
    if x * a <= v_max * v_max:  # triangle: the peak speed sqrt(a x) stays below v_max
        t = math.sqrt(x / a)
        return [(t, a), (t, -a)]
    t_acc = v_max / a
    return [(t_acc, a), (x / v_max - t_acc, 0.0), (t_acc, -a)]


def _phases(x: float, v0: float, v_max: float, a: float) -> list[tuple[float, float]]:
    """Time-optimal phases from (0, v0) to rest at x, for x >= 0 (mirror beforehand)."""
    if v0 < 0.0:
        # Moving away: stop first (covering v0^2 / 2a the wrong way), then rest-to-rest.
        t = -v0 / a
        return [(t, a), *_rest_to_rest(x + v0 * v0 / (2.0 * a), v_max, a)]
    d_stop = v0 * v0 / (2.0 * a)
    if d_stop >= x - 1e-12:
        # Cannot stop before x: brake to rest (overshooting by d_stop - x), then come back.
        back = _rest_to_rest(d_stop - x, v_max, a)
        return [(v0 / a, -a), *((d, -acc) for d, acc in back)]
    if v0 > v_max:
        # Too fast for the limit: brake down to v_max, cruise, brake to rest.
        t1 = (v0 - v_max) / a
        cruise = (x - d_stop) / v_max
        return [(t1, -a), (cruise, 0.0), (v_max / a, -a)]
    v_peak_sq = a * x + 0.5 * v0 * v0  # accelerate to v_peak, then brake: covers exactly x
    if v_peak_sq <= v_max * v_max:
        v_peak = math.sqrt(v_peak_sq)
        return [((v_peak - v0) / a, a), (v_peak / a, -a)]
    t_acc = (v_max - v0) / a
    cruise = (x - (v_max * v_max - v0 * v0) / (2.0 * a) - v_max * v_max / (2.0 * a)) / v_max
    return [(t_acc, a), (cruise, 0.0), (v_max / a, -a)]


def _rest_to_rest_time(x: float, v_max: float, a: float) -> float:
    if x <= 0.0:
        return 0.0
    if x * a <= v_max * v_max:
        return 2.0 * math.sqrt(x / a)
    return x / v_max + v_max / a


def _duration(x: float, v0: float, v_max: float, a: float) -> float:
    """Duration of `profile_1d(0, v0, x, v_max, a)` in closed form (the sync's hot call).

    The same cases as `_phases`, without building the phases.
    """
    if x < 0.0 or (x == 0.0 and v0 < 0.0):
        x, v0 = -x, -v0
    if v0 < 0.0:
        return -v0 / a + _rest_to_rest_time(x + v0 * v0 / (2.0 * a), v_max, a)
    d_stop = v0 * v0 / (2.0 * a)
    if d_stop >= x - 1e-12:
        return v0 / a + _rest_to_rest_time(d_stop - x, v_max, a)
    if v0 > v_max:
        return (v0 - v_max) / a + (x - d_stop) / v_max + v_max / a
    v_peak_sq = a * x + 0.5 * v0 * v0
    if v_peak_sq <= v_max * v_max:
        return (2.0 * math.sqrt(v_peak_sq) - v0) / a
    return (v_max - v0) / a + (x - (2.0 * v_max * v_max - v0 * v0) / (2.0 * a)) / v_max + v_max / a


def _log_ratio(a: float, b: float) -> float:
    """log(a / b), kept finite for zero durations."""
    return math.log(max(a, 1e-12) / max(b, 1e-12))


def _sync_alpha(
    dx: float,
    dy: float,
    v0x: float,
    v0y: float,
    v_max: float,
    a_max: float,
    iterations: int,
    tolerance: float,
) -> float:
    """The split alpha of the limits at which both axes take the same time (see profile_2d)."""
    eps = 1e-6
    lo, hi = eps, math.pi / 2.0 - eps
    c, s = math.cos(lo), math.sin(lo)
    tx_lo, ty_lo = (
        _duration(dx, v0x, v_max * c, a_max * c),
        _duration(dy, v0y, v_max * s, a_max * s),
    )
    if tx_lo >= ty_lo:
        return lo
    c, s = math.cos(hi), math.sin(hi)
    tx_hi, ty_hi = (
        _duration(dx, v0x, v_max * c, a_max * c),
        _duration(dy, v0y, v_max * s, a_max * s),
    )
    if tx_hi <= ty_hi:
        return hi
    if min(tx_lo, ty_lo, tx_hi, ty_hi) <= 0.0 or not math.isfinite(tx_lo + ty_lo + tx_hi + ty_hi):
        return 0.5 * (lo + hi)  # a degenerate axis (zero time): no synchronisation to find
    f_lo, f_hi = _log_ratio(tx_lo, ty_lo), _log_ratio(tx_hi, ty_hi)
    alpha = 0.5 * (lo + hi)
    side = 0
    for _ in range(iterations):
        if f_hi == f_lo:
            break  # flat: both axes take the same time for every split
        alpha = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        c, s = math.cos(alpha), math.sin(alpha)
        fa = _log_ratio(
            _duration(dx, v0x, v_max * c, a_max * c), _duration(dy, v0y, v_max * s, a_max * s)
        )
        if abs(fa) < tolerance:
            break
        if fa > 0.0:
            hi, f_hi = alpha, fa
            if side == 1:
                f_lo *= 0.5  # Illinois: stop the stale end from stalling convergence
            side = 1
        else:
            lo, f_lo = alpha, fa
            if side == -1:
                f_hi *= 0.5
            side = -1
    return alpha


def _velocity_after(x: float, v0: float, v_max: float, a: float, t: float) -> tuple[float, float]:
    """(velocity at t, total duration) of the 1D profile from (0, v0) to rest at x."""
    flip = x < 0.0 or (x == 0.0 and v0 < 0.0)
    if flip:
        x, v0 = -x, -v0
    v, total = v0, 0.0
    for dur, acc in _phases(x, v0, v_max, a):
        if t > 0.0:
            h = dur if t > dur else t
            v += acc * h
            t -= h
        total += dur
    return (-v if flip else v), total


def next_velocity_ref(
    pos: tuple[float, float],
    vel: tuple[float, float],
    target: tuple[float, float],
    v_max: float,
    a_max: float,
    dt: float,
    iterations: int = 14,
) -> tuple[float, float]:
    """The world velocity to command now: where the synchronized profile is after one frame.

    A profile that ends within the frame commands rest (CMDragons' last-frame special case): the
    robot is then less than a_max * dt^2 / 4 (0.4 mm) from the target, and stays put.

    Each axis keeps its share of v_max, but while one axis brakes down to its share and the other
    speeds up the two together can exceed v_max; the command is therefore capped at v_max (or,
    for a robot still faster than that, at its speed less one frame of braking).
    """
    dx, dy = target[0] - pos[0], target[1] - pos[1]
    alpha = _sync_alpha(dx, dy, vel[0], vel[1], v_max, a_max, iterations, 1e-5)
    c, s = math.cos(alpha), math.sin(alpha)
    vx, tx = _velocity_after(dx, vel[0], v_max * c, a_max * c, dt)
    vy, ty = _velocity_after(dy, vel[1], v_max * s, a_max * s, dt)
    if max(tx, ty) <= dt:
        return 0.0, 0.0
    speed = math.hypot(vx, vy)
    cap = max(v_max, math.hypot(vel[0], vel[1]) - a_max * dt)
    if speed > cap:
        vx, vy = vx * cap / speed, vy * cap / speed
    return vx, vy


def next_angular_velocity_ref(heading, omega, target, w_max, alpha_max, dt):
    # profile_1d is unchanged Python (its phases are compared with _phases above).
    from smallsize.navigation.motion import profile_1d

    err = math.remainder(target - heading, 2.0 * math.pi)
    prof = profile_1d(0.0, omega, err, w_max, alpha_max)
    if prof.duration <= dt:
        return 0.0 if abs(err) < 1e-3 else max(-w_max, min(w_max, err / dt))
    return prof.velocity(dt)


# ----- point queries (obstacles.py before numba) -------------------------------------------------

_FREE_EPS = 1e-4
_RING_ANGLES = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)
_RING_RADII = np.array([0.03, 0.06, 0.1, 0.15, 0.22, 0.3, 0.4, 0.55, 0.75, 1.0, 1.4, 2.0, 3.0])
_RING = (
    _RING_RADII[:, None, None]
    * np.stack([np.cos(_RING_ANGLES), np.sin(_RING_ANGLES)], axis=-1)[None, :, :]
).reshape(-1, 2)


def _matrices(obs):
    """The old ObstacleSet's cached arrays: p @ Xa + k per obstacle column, r^2, half-lengths."""
    c, b, h = obs.circles, obs.boxes, obs.halfplanes
    C, R, H = len(c), len(b), len(h)
    Xa = np.empty((2, C + 2 * R + H))
    Xa[:, :C] = -2.0 * c[:, :2].T
    Xa[0, C : C + R] = b[:, 2]
    Xa[1, C : C + R] = b[:, 3]
    Xa[0, C + R : C + 2 * R] = -b[:, 3]
    Xa[1, C + R : C + 2 * R] = b[:, 2]
    Xa[:, C + 2 * R :] = -h[:, :2].T
    k = np.empty(C + 2 * R + H)
    k[:C] = c[:, 0] * c[:, 0] + c[:, 1] * c[:, 1] - c[:, 2] * c[:, 2]
    k[C : C + R] = -(b[:, 0] * b[:, 2] + b[:, 1] * b[:, 3])
    k[C + R : C + 2 * R] = b[:, 0] * b[:, 3] - b[:, 1] * b[:, 2]
    k[C + 2 * R :] = h[:, 2]
    return Xa, k, c[:, 2] * c[:, 2], np.concatenate([b[:, 4], b[:, 5]]), h[:, 2], R


def points_free_ref(self, p, mask=None):
    """(P,) True where the point (rows of (P, 2)) is outside every obstacle.

    Boundaries count as free, so a point placed on a boundary by `nearest_free` is usable.
    mask: optional (P, len(self)) bool, which obstacles count for each point.
    """
    _Xa, _k, _r2, _h, _c, _R = _matrices(self)
    p = np.asarray(p, dtype=np.float64).reshape(-1, 2)
    g = p @ _Xa + _k
    C, R = len(_r2), _R
    parts = []
    if C:
        parts.append(g[:, :C] + (p[:, 0] * p[:, 0] + p[:, 1] * p[:, 1])[:, None] < -1e-12)
    if R:
        inside = np.abs(g[:, C : C + 2 * R]) < _h - 1e-9
        parts.append(inside[:, :R] & inside[:, R:])
    if len(_c):
        parts.append(g[:, C + 2 * R :] < -1e-9)
    if not parts:
        return np.ones(len(p), dtype=bool)
    hit = parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)
    if mask is not None:
        hit &= mask
    return ~hit.any(axis=1)


def _along_line_ref(self, q, t, mask, clearance):
    """The points of the line q + s t where it leaves each obstacle (grown by clearance), in
    the order the kernel tries them: each disc's two crossings, each box's slab exits, each
    half-plane's inset boundary."""
    C, R = len(self.circles), len(self.boxes)
    on = np.ones(len(self), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    n = np.array([-t[1], t[0]])
    out = []
    c = self.circles[on[:C]]
    w = c[:, :2] - q
    sc, dn = w @ t, w @ n
    r = c[:, 2] + clearance
    hit = dn * dn < r * r
    h = np.sqrt(np.where(hit, r * r - dn * dn, 0.0))
    s = np.stack([sc - h, sc + h], axis=1)[hit].reshape(-1)
    out.append(q + s[:, None] * t)
    b = self.boxes[on[C : C + R]]
    u, v = b[:, 2:4], np.stack([-b[:, 3], b[:, 2]], axis=1)
    lo, hi = np.full(len(b), -np.inf), np.full(len(b), np.inf)
    for axis, half in ((u, b[:, 4] + clearance), (v, b[:, 5] + clearance)):
        a, d = ((q - b[:, :2]) * axis).sum(1), axis @ t
        par = np.abs(d) < 1e-12
        ds = np.where(par, 1.0, d)
        t1, t2 = (-half - a) / ds, (half - a) / ds
        lo = np.where(
            par, np.where(np.abs(a) >= half, np.inf, lo), np.maximum(lo, np.minimum(t1, t2))
        )
        hi = np.where(
            par, np.where(np.abs(a) >= half, -np.inf, hi), np.minimum(hi, np.maximum(t1, t2))
        )
    ok = lo < hi
    s = np.stack([lo, hi], axis=1)[ok].reshape(-1)
    out.append(q + s[:, None] * t)
    pl = self.halfplanes[on[C + R :]]
    nd = pl[:, :2] @ t
    cross = np.abs(nd) > 1e-12
    s = (pl[cross, 2] - clearance - pl[cross, :2] @ q) / nd[cross]
    out.append(q + s[:, None] * t)
    return np.concatenate(out)


def nearest_free_ref(self, p, mask=None, clearance=_FREE_EPS):
    """The free point nearest to p: p itself when free.

    First candidates are p's projections onto the boundary of each obstacle that contains it
    (exact when one obstacle holds p), and for each half-plane p is outside, the exits of the
    line just inside it; if none of them is free (overlapping obstacles), rings of points
    around p out to 3 m (doubling until they reach past every disc and box), and the nearest
    free one is pulled back toward p as far as it stays free. Returns p unchanged when no
    candidate is free (a world that is all obstacle), so the caller always gets a point.
    mask: optional (len(self),) bool, which obstacles count. clearance: how far beyond the
    boundary a projected point is placed.
    """
    _Xa, _k, _r2, _h, _c, _R = _matrices(self)
    p = np.asarray(p, dtype=np.float64).reshape(2)
    g = p @ _Xa + _k
    C, R = len(_r2), _R
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        mc, mb, mh = mask[:C], mask[C : C + R], mask[C + R :]
    else:
        mc = np.ones(C, dtype=bool)
        mb = np.ones(R, dtype=bool)
        mh = np.ones(len(_c), dtype=bool)

    def free(pts):
        m = None if mask is None else np.broadcast_to(mask, (len(pts), len(mask)))
        return points_free_ref(self, pts, m)

    cands = []
    reach = [0.0]  # how far the masked discs and boxes (and the overstepped planes) extend
    if C:
        reach += list((np.hypot(*(p - self.circles[:, :2]).T) + self.circles[:, 2])[mc])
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
        reach += list((np.hypot(w[:R], w[R:]) + _h[:R] + _h[R:])[mb])
        inside = (np.abs(w[:R]) < _h[:R]) & (np.abs(w[R:]) < _h[R:]) & mb
        if inside.any():
            b = self.boxes[inside]
            u, v = b[:, 2:4], np.stack([-b[:, 3], b[:, 2]], axis=1)
            du, dv = w[:R][inside], w[R:][inside]
            hu, hv = b[:, 4:5] + clearance, b[:, 5:6] + clearance
            cu = b[:, :2] + dv[:, None] * v
            cv = b[:, :2] + du[:, None] * u
            cands += [cu + hu * u, cu - hu * u, cv + hv * v, cv - hv * v]
    if len(_c):
        over = np.where(mh, -g[C + 2 * R :], 0.0)
        if (over > 0.0).any():
            reach += list(over)
            h = self.halfplanes
            proj = p - (np.maximum(over, 0.0) + clearance)[:, None] * h[:, :2]
            for k in range(len(h)):
                cands.append(proj[k : k + 1])
                if over[k] > 0.0:  # along the line just inside: its projection may be blocked
                    t = np.array([-h[k, 1], h[k, 0]])
                    cands.append(_along_line_ref(self, proj[k], t, mask, clearance))
            # Outside two half-planes at once (a corner): both projections together.
            cands.append(p - ((np.maximum(over, 0.0) + _FREE_EPS)[:, None] * h[:, :2]).sum(0)[None])
    if cands:
        pts = np.concatenate(cands)
        ok = free(pts)
        if ok.any():
            pts = pts[ok]
            d2 = ((pts - p) ** 2).sum(axis=1)
            return pts[int(np.argmin(d2))].copy()
    if free(p[None])[0]:
        return p.copy()
    scale = 1.0
    for _ in range(12):
        pts = p + scale * _RING
        ok = free(pts)
        if ok.any() or scale * _RING_RADII[-1] > max(reach):
            break
        scale *= 2.0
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


class FrameRef:
    """`navigator._Frame` as it was before its static columns were cached and its arrays built
    with fewer NumPy calls: the same obstacle columns, kinds and masks."""

    def __init__(
        self,
        nav: Navigator,
        world: WorldState,
        active: list[tuple[NavTarget, object]],
        rules: NavigationRules,
    ) -> None:
        prm, r_self = nav.params, nav.limits.radius
        f = world.field
        # All robots, ours first: positions, velocities, radii (robots are all rule-sized).
        robots = list(world.ours) + list(world.theirs)
        n_ours = len(world.ours)
        if robots:
            rp = np.concatenate([r.pos for r in robots]).astype(np.float64).reshape(-1, 2)
            rv = np.concatenate([r.vel for r in robots]).astype(np.float64).reshape(-1, 2)
        else:
            rp = rv = np.zeros((0, 2))
        ok = np.isfinite(rp).all(axis=1)
        rv[~np.isfinite(rv)] = 0.0
        is_ours = np.arange(len(robots)) < n_ours
        index_of = {robots[k].robot_id: k for k in range(n_ours)}
        self_idx = np.array([index_of[tg.robot_id] for tg, _ in active], dtype=np.int64)
        # The safety search predicts everyone it does not drive at constant velocity.
        other = ok.copy()
        other[self_idx] = False
        self.others_pos = rp[other]
        self.others_vel = rv[other]
        self.others_radius = np.full(int(other.sum()), f.max_robot_radius)

        # Each robot is a disc; a moving one is the stadium its disc sweeps within the
        # look-ahead at constant velocity (the end discs plus the box between them).
        base = f.max_robot_radius + r_self + prm.robot_margin
        sweep_t = np.where(is_ours, prm.sweep_time_ours, prm.sweep_time_theirs)
        speed = np.hypot(rv[:, 0], rv[:, 1])
        moving = ok & (speed > prm.sweep_min_speed) & (sweep_t > 0.0)
        idx_all = np.flatnonzero(ok)
        idx_mov = np.flatnonzero(moving)
        ends = rp[idx_mov] + rv[idx_mov] * sweep_t[idx_mov, None]
        discs = [
            np.column_stack([rp[idx_all], np.full(len(idx_all), base)]),
            np.column_stack([ends, np.full(len(idx_mov), base)]),
        ]
        kinds = [np.full(len(idx_all) + len(idx_mov), _ROBOT)]
        owners = [np.concatenate([idx_all, idx_mov])]
        sweep_box = np.empty((len(idx_mov), 6))
        if len(idx_mov):
            u = rv[idx_mov] / speed[idx_mov, None]
            sweep_box[:, 0:2] = 0.5 * (rp[idx_mov] + ends)
            sweep_box[:, 2:4] = u
            sweep_box[:, 4] = 0.5 * speed[idx_mov] * sweep_t[idx_mov]
            sweep_box[:, 5] = base
        ball = np.asarray(world.ball.pos[:2], dtype=np.float64)
        ball_ok = bool(np.all(np.isfinite(ball)))

        def add_discs(rows, kind):
            rows = np.asarray(rows, dtype=np.float64).reshape(-1, 3)
            discs.append(rows)
            kinds.append(np.full(len(rows), kind))
            owners.append(np.full(len(rows), -1))

        if ball_ok and any(tg.avoid_ball for tg, _ in active):
            add_discs([ball[0], ball[1], f.ball_radius + r_self + prm.ball_margin], _BALL)
        if ball_ok and rules.ball_keepout is not None:
            keep = rules.ball_keepout + r_self + prm.ball_keepout_margin
            add_discs([ball[0], ball[1], keep], _KEEPOUT)
        if rules.center_circle:
            add_discs([0.0, 0.0, f.center_circle_radius + r_self + prm.zone_margin], _CIRCLE)
        boxes = [sweep_box, nav._goals]
        box_kinds = [np.full(len(idx_mov), _ROBOT), np.full(2, _GOAL)]
        box_owner = np.concatenate([idx_mov, np.full(len(nav._goals), -1)])
        da = nav._own_da
        grow = r_self + prm.zone_margin
        boxes.append(np.array([box_from_rect(da.x_min, da.x_max, da.y_min, da.y_max, grow)]))
        box_kinds.append(np.array([_OWN_DA]))
        da = nav._their_da
        grow_t = grow + rules.their_defense_area_distance
        if rules.their_defense_area_distance > 0.0:
            # STOP's 0.2 m line is judged at once after its grace, with noisy vision: more room.
            grow_t += prm.zone_margin
        boxes.append(np.array([box_from_rect(da.x_min, da.x_max, da.y_min, da.y_max, grow_t)]))
        box_kinds.append(np.array([_THEIR_DA]))
        if rules.placement is not None:
            pd, pb = stadium(
                rules.placement[0],
                rules.placement[1],
                rules.placement_distance + r_self + prm.zone_margin,
            )
            add_discs(pd, _PLACE)
            boxes.append(pb)
            box_kinds.append(np.array([_PLACE_BOX]))
        planes = [nav._keep_in]
        plane_kinds = [np.full(4, _KEEP_IN)]
        if rules.own_half:
            planes.append(np.array([[1.0, 0.0, -(r_self + prm.zone_margin)]]))
            plane_kinds.append(np.array([_OWN_HALF]))
        if rules.penalty_line_x is not None:
            side = rules.penalty_side  # -1: keep x <= line - r; +1: keep x >= line + r
            edge = r_self + prm.zone_margin
            planes.append(
                np.array([[-side * 1.0, 0.0, -side * (rules.penalty_line_x + side * edge)]])
            )
            plane_kinds.append(np.array([_PENALTY]))
        disc_arr = np.concatenate(discs)
        box_arr = np.concatenate(boxes)
        plane_arr = np.concatenate(planes)
        kind = np.concatenate([*kinds, *box_kinds, *plane_kinds])
        n_fixed_boxes = len(box_arr) - len(box_owner)
        owner_all = np.concatenate(
            [*owners, box_owner, np.full(n_fixed_boxes + len(plane_arr), -1)]
        )
        self.obstacles = ObstacleSet(disc_arr, box_arr, plane_arr, bounds=nav._bounds)
        self.kind = kind

        # Masks: which columns apply to which of the active robots. A table of which kinds
        # apply to each robot, then every column by its kind, minus the robot's own disc(s).
        allowed = np.ones((len(active), _N_KINDS), dtype=bool)
        for i, (tg, _) in enumerate(active):
            a = allowed[i]
            a[_BALL] = tg.avoid_ball
            if not rules.binds(tg.robot_id):
                a[[_KEEPOUT, _CIRCLE, _PLACE, _PLACE_BOX, _OWN_HALF, _PENALTY]] = False
            if tg.is_goalie or tg.allow_own_defense_area:
                a[_OWN_DA] = False
            if tg.allow_their_defense_area:
                a[_THEIR_DA] = False
            if tg.is_goalie:
                a[_PENALTY] = False
            if tg.allow_outside_field:
                a[_KEEP_IN] = False
        masks = allowed[:, kind]
        masks &= owner_all[None, :] != self_idx[:, None]
        self.masks = masks
