"""Dynamic safety search (Bruce & Veloso, "Safe multirobot navigation within dynamics constraints",
Proc. IEEE 2006), checking all of our robots' next commands together.

The invariant: every robot can always brake to a stop without touching another robot or a wall.
A command (the velocity to reach by the end of the next frame) gives a robot a trajectory of three
parabolic pieces: the frame's constant acceleration to the commanded velocity, braking at
`brake` straight back to rest, and standing still. Two of our robots are safe together when their
trajectories never come closer than the sum of their radii plus `margin`; an opponent (or one of
our robots that the navigator does not drive this frame) is predicted at constant velocity, and
only until our robot has stopped (what it does after that is not ours to avoid); walls and goals
must not be reached before the robot stops.

Trajectories are sampled every `sample_dt`; between samples the relative motion of two robots is
taken as linear, and the closest approach on each such piece is computed exactly (the error of the
linearization is below a * h^2 / 8: 1.7 mm at 12 m/s^2 relative acceleration and h = 1/30 s).

Robots are processed in priority order. If all desired commands are safe together, they are kept
(one check for the whole team). Otherwise, going down the priority list, each robot's
desired command is checked against the robots already processed (with their final commands) and
those still to come (with their braking trajectories: whatever they are given later, braking is
what the check of their own turn falls back to). An unsafe command is replaced by the safe one
nearest to it among random commands within the robot's acceleration and speed limits (and
braking); when none is safe, the one that keeps the largest clearance is taken.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np

__all__ = ["SafetyParams", "SafetyResult", "StaticObstacles", "safety_search"]


@dataclass(frozen=True)
class SafetyParams:
    """Dynamic safety search settings."""

    # m, gap kept between robot edges on every braking trajectory (beyond just not touching):
    # covers the robots' tracking lag (about 0.03 m/s behind the command, ~1 cm over a stop)
    margin: float = 0.03
    # s, spacing of the braking trajectories' samples after the frame's ramp: the linearization
    # error between samples is below 12 m/s^2 * h^2 / 8 = 1.7 mm at h = 1/30 s, far inside margin
    sample_dt: float = 1.0 / 30.0
    # random commands tried for an unsafe robot (plus braking and coasting)
    candidates: int = 48
    # share of the robot's braking limit assumed for the stop: the real robot must manage it
    brake_fraction: float = 0.9


@dataclass(frozen=True)
class StaticObstacles:
    """Walls and goals for the safety check, grown by the robot radius (robot = point).

    keep_in: (x_min, x_max, y_min, y_max) the robot centre must stay in (the wall minus the
    radius). boxes: (k, 4) axis-aligned x_min, x_max, y_min, y_max the centre must stay out of
    (the goals' walls plus the radius).
    """

    keep_in: tuple[float, float, float, float]
    boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))


@dataclass(frozen=True)
class SafetyResult:
    commands: np.ndarray  # (n, 2) world velocities to command
    changed: np.ndarray  # (n,) bool: the desired command was replaced
    unsafe: np.ndarray  # (n,) bool: no safe command was found (the least bad one is used)
    clearance: np.ndarray  # (n,) m, smallest gap beyond the margin on the chosen trajectory


# The search's inner loops run compiled: sampled trajectories, their gaps to walls and goals, and
# closest approaches between pairs. In NumPy most of the search's time went to call overhead on
# these small arrays (11 robots, ~16 samples, ~50 candidates).


@numba.njit(cache=True)
def _trajectory_row(px, py, vx, vy, cx, cy, brake, dt, times, X, Y):
    """One robot's positions at `times` into X, Y (frame ramp, brake to rest, stand); returns
    the time it comes to rest.

    x(t) = p + v t1 + (c - v) t1^2 / (2 dt) + c_hat * (|c| tau - b tau^2 / 2), with t1 the time
    spent in the frame's ramp and tau the time spent braking.
    """
    speed = math.hypot(cx, cy)
    tb = speed / brake
    k_brake = 0.5 * brake / max(speed, 1e-12)
    for k in range(times.shape[0]):
        t = times[k]
        t1 = min(t, dt)
        t1h = 0.5 * t1 * t1 / dt
        tau = min(max(t - dt, 0.0), tb)
        bt = tau - k_brake * tau * tau
        X[k] = px + vx * t1 + (cx - vx) * t1h + cx * bt
        Y[k] = py + vy * t1 + (cy - vy) * t1h + cy * bt
    return dt + tb


@numba.njit(cache=True)
def _trajectories_into(p, v, c, brake, dt, times, X, Y, t_stop):
    for i in range(c.shape[0]):
        t_stop[i] = _trajectory_row(
            p[i, 0], p[i, 1], v[i, 0], v[i, 1], c[i, 0], c[i, 1], brake[i], dt, times, X[i], Y[i]
        )


def _trajectories(p, v, c, brake, dt, times):
    """Positions at `times` for commands c (N, 2): (X, Y, t_stop), (N, K) coordinates and (N,)
    the time each robot comes to rest."""
    n = len(c)
    X, Y, t_stop = np.empty((n, len(times))), np.empty((n, len(times))), np.empty(n)
    _trajectories_into(
        np.ascontiguousarray(p, dtype=np.float64).reshape(n, 2),
        np.ascontiguousarray(v, dtype=np.float64).reshape(n, 2),
        np.ascontiguousarray(c, dtype=np.float64).reshape(n, 2),
        np.ascontiguousarray(brake, dtype=np.float64).reshape(n),
        dt,
        times,
        X,
        Y,
        t_stop,
    )
    return X, Y, t_stop


@numba.njit(cache=True)
def _static_gap(X, Y, keep_in, boxes):
    """Smallest distance (m, negative = violation) of one sampled trajectory to walls and goals:
    keep_in (x_min, x_max, y_min, y_max), boxes (k, 4) to stay out of."""
    x0, x1, y0, y1 = keep_in[0], keep_in[1], keep_in[2], keep_in[3]
    gap = math.inf
    for k in range(X.shape[0]):
        gap = min(gap, X[k] - x0, x1 - X[k], Y[k] - y0, y1 - Y[k])
    for j in range(boxes.shape[0]):
        depth = -math.inf  # how deep its deepest sample gets into the box; <= 0: never inside
        for k in range(X.shape[0]):
            dx = min(X[k] - boxes[j, 0], boxes[j, 1] - X[k])
            dy = min(Y[k] - boxes[j, 2], boxes[j, 3] - Y[k])
            depth = max(depth, min(dx, dy))
        if depth > 0.0:
            gap = min(gap, -depth)
    return gap


@numba.njit(cache=True)
def _closest(X1, Y1, X2, Y2, times, t_live):
    """Closest approach of two sampled trajectories, their relative motion linear between
    samples, over the pieces that start at or before t_live (inf: all; none: inf)."""
    best = math.inf
    for k in range(X1.shape[0] - 1):
        if times[k] > t_live:
            break
        x0, y0 = X1[k] - X2[k], Y1[k] - Y2[k]
        ex, ey = (X1[k + 1] - X2[k + 1]) - x0, (Y1[k + 1] - Y2[k + 1]) - y0
        s = -(x0 * ex + y0 * ey) / max(ex * ex + ey * ey, 1e-18)
        s = min(max(s, 0.0), 1.0)
        qx, qy = x0 + s * ex, y0 + s * ey
        best = min(best, qx * qx + qy * qy)
    return math.sqrt(best)


@numba.njit(cache=True)
def _team_gaps(pos, X, Y, t_stop, times, keep_in, boxes, OX, OY, orad, near_o, near_p, radius, m):
    """Gaps (beyond the margin m) of our robots' trajectories X, Y (n, K) from pos (n, 2):
    start_ok (n,) where the robot starts within the walls and outside the goals (a robot that
    does not is not held to them: driving back in is the planner's job), solo (n,) to walls and
    opponents, gaps (n,) with teammates too, gap_dd (n, n) between teammates within reach (inf
    elsewhere). Opponents count until our robot stands."""
    n = X.shape[0]
    start_ok = np.empty(n, dtype=np.bool_)
    solo = np.full(n, math.inf)
    for i in range(n):
        start_ok[i] = _static_gap(pos[i, 0:1], pos[i, 1:2], keep_in, boxes) >= 0.0
        if start_ok[i]:
            solo[i] = _static_gap(X[i], Y[i], keep_in, boxes)
        for j in range(OX.shape[0]):
            if near_o[i, j]:
                d = _closest(X[i], Y[i], OX[j], OY[j], times, t_stop[i])
                solo[i] = min(solo[i], d - (radius[i] + orad[j] + m))
    gaps = solo.copy()
    gap_dd = np.full((n, n), math.inf)
    for i in range(n):
        for j in range(i + 1, n):
            if near_p[i, j]:
                d = _closest(X[i], Y[i], X[j], Y[j], times, math.inf) - (radius[i] + radius[j] + m)
                gap_dd[i, j] = gap_dd[j, i] = d
                gaps[i] = min(gaps[i], d)
                gaps[j] = min(gaps[j], d)
    return start_ok, solo, gaps, gap_dd


@numba.njit(cache=True)
def _pair_gaps(X, Y, CX, CY, times, pairs, radius, m):
    """(n, n) gap of trajectory X[i] to CX[j] where pairs[i, j], inf elsewhere."""
    n = X.shape[0]
    out = np.full((n, n), math.inf)
    for i in range(n):
        for j in range(n):
            if pairs[i, j]:
                d = _closest(X[i], Y[i], CX[j], CY[j], times, math.inf)
                out[i, j] = d - (radius[i] + radius[j] + m)
    return out


@numba.njit(cache=True)
def _candidate_gaps(
    me,
    p,
    v,
    cands,
    brake,
    dt,
    times,
    start_ok,
    keep_in,
    boxes,
    CX,
    CY,
    mates,
    radius,
    OX,
    OY,
    orad,
    opps,
    m,
):
    """(N,) smallest gap beyond the margin m of robot `me`'s candidate commands cands (N, 2):
    to walls and goals, to teammates `mates` on their current trajectories CX, CY, and to
    opponents `opps` until the candidate stands."""
    K = times.shape[0]
    X, Y = np.empty(K), np.empty(K)
    out = np.empty(cands.shape[0])
    for c in range(cands.shape[0]):
        t_stop = _trajectory_row(
            p[0], p[1], v[0], v[1], cands[c, 0], cands[c, 1], brake, dt, times, X, Y
        )
        gap = _static_gap(X, Y, keep_in, boxes) if start_ok else math.inf
        for j in mates:
            d = _closest(X, Y, CX[j], CY[j], times, math.inf)
            gap = min(gap, d - (radius[j] + radius[me] + m))
        for j in opps:
            d = _closest(X, Y, OX[j], OY[j], times, t_stop)
            gap = min(gap, d - (orad[j] + radius[me] + m))
        out[c] = gap
    return out


# m of clearance an unsafe robot gives up to stay out of the keep-out disc.
KEEP_OUT_PENALTY = 0.03
# m beyond the keep-out disc from where a replacement may not stop nearer the disc's centre:
# an evasion gains speed toward the ball over several frames before it could cross.
KEEP_OUT_APPROACH = 0.1


def _stops_deeper_in(p, v, cand, brake, dt, keep_out) -> np.ndarray:
    """(N,) whether each candidate command's stopping point lies in the keep-out disc (grown by
    KEEP_OUT_APPROACH) and nearer its centre than braking now would stop (the frame's ramp,
    then braking at `brake`)."""
    cx, cy, r, _ = keep_out
    sp = np.hypot(cand[:, 0], cand[:, 1])
    stop = p + 0.5 * (v + cand) * dt + cand * (sp / (2.0 * brake))[:, None]
    d_stop = np.hypot(stop[:, 0] - cx, stop[:, 1] - cy)
    speed = math.hypot(v[0], v[1])
    slow = max(speed - brake * dt, 0.0) / max(speed, 1e-12)  # braking's command, as a factor
    vb = (v[0] * slow, v[1] * slow)
    sb = speed * slow / (2.0 * brake)
    bx = p[0] + 0.5 * (v[0] + vb[0]) * dt + vb[0] * sb
    by = p[1] + 0.5 * (v[1] + vb[1]) * dt + vb[1] * sb
    d_brake = math.hypot(bx - cx, by - cy)
    return (d_stop < r + KEEP_OUT_APPROACH) & (d_stop < d_brake - 1e-3)


def safety_search(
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
    keep_out: tuple[float, float, float, np.ndarray] | None = None,
) -> SafetyResult:
    """Safe next-frame velocity commands for our n robots (all arrays in the world frame, SI).

    pos, vel, desired: (n, 2). accel, brake, v_max, radius: (n,) each robot's limits (brake is the
    full limit; `brake_fraction` of it is assumed). order: robot indices, highest priority first.
    others_*: (m, ...) robots predicted at constant velocity (opponents, robots not driven now).
    keep_out: (x, y, r, applies (n,) bool), a disc the robots' centres must not enter by the
    rules (the ball in STOP or at their free kick). Where a desired command is replaced, the
    replacements that stop nearer its centre, near or inside it, are taken only if no other
    will do: evading an opponent that drives at us must not carry us to the ball (a foul).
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
    if static is not None:
        keep_in = np.array(static.keep_in, dtype=np.float64)
        boxes = np.ascontiguousarray(np.asarray(static.boxes, dtype=np.float64).reshape(-1, 4))
    else:
        keep_in, boxes = np.array([-np.inf, np.inf, -np.inf, np.inf]), np.zeros((0, 4))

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

    # One check for the whole team: are the desired commands safe together? solo: walls and
    # opponents only; gap_dd: desired vs desired, for teammates within reach.
    X, Y, t_stop = _trajectories(pos, vel, desired, b, dt, times)
    start_ok, solo, gaps, gap_dd = _team_gaps(
        pos, X, Y, t_stop, times, keep_in, boxes, OX, OY, orad, near_o, near_p, radius, prm.margin
    )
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
    gap_db = _pair_gaps(X, Y, CX, CY, times, near_p & check[None, :], radius, prm.margin)
    out_gap = gaps.copy()
    done = np.zeros(n, dtype=bool)

    def clearance(me, cands, CX, CY):
        """(N,) smallest gap beyond the margin of robot `me`'s candidate commands (N, 2),
        against our other robots' current trajectories CX, CY (n, K) and the opponents."""
        return _candidate_gaps(
            me,
            pos[me],
            vel[me],
            np.ascontiguousarray(cands),
            b[me],
            dt,
            times,
            start_ok[me],
            keep_in,
            boxes,
            CX,
            CY,
            np.flatnonzero(near_p[me]),
            radius,
            OX,
            OY,
            orad,
            np.flatnonzero(near_o[me]),
            prm.margin,
        )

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
            g0 = float(clearance(i, desired[row], CX, CY)[0])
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
            gc = clearance(i, cand, CX, CY)
            ok = gc >= 0.0
            changed[i] = True
            enters = None
            if keep_out is not None and keep_out[3][i]:
                enters = _stops_deeper_in(pos[i], vel[i], cand, b[i], dt, keep_out)
            if ok.any():
                dv = cand - desired[i]
                cost = (dv * dv).sum(axis=1)
                if enters is not None and (ok & ~enters).any():
                    ok &= ~enters
                j = int(np.argmin(np.where(ok, cost, np.inf)))
            else:
                # No safe command: the largest clearance, a little less for one into the disc.
                score = gc if enters is None else np.where(enters, gc - KEEP_OUT_PENALTY, gc)
                j = int(np.argmax(score))
                unsafe[i] = True
            choice, gi = cand[j], gc[j]
        final[i] = choice
        out_gap[i] = gi
        done[i] = True
        _trajectory_row(*pos[i], *vel[i], *final[i], b[i], dt, times, CX[i], CY[i])
    return SafetyResult(final, changed, unsafe, out_gap)
