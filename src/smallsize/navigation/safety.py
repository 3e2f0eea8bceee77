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
(one vectorized check for the whole team). Otherwise, going down the priority list, each robot's
desired command is checked against the robots already processed (with their final commands) and
those still to come (with their braking trajectories: whatever they are given later, braking is
what the check of their own turn falls back to). An unsafe command is replaced by the safe one
nearest to it among random commands within the robot's acceleration and speed limits (and
braking); when none is safe, the one that keeps the largest clearance is taken.
"""

from __future__ import annotations

from dataclasses import dataclass, field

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
