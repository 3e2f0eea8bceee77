"""The robot filters' inner loops, compiled with numba (see robots.py for the model).

NumPy over the robots of a packet costs a few microseconds per array operation and the IMM needs
dozens of them, which put one camera packet near 0.6 ms; these loops do the same arithmetic per
robot in about a microsecond. The state lives in RobotBank's arrays; the kernels change them in
place. Parameter vector `p` (float64), by index below.
"""

from __future__ import annotations

import math

import numba
import numpy as np

# parameter indices
(
    P_ACCEL_PSD,
    P_ACCEL_PSD_CMD,
    P_JERK_PSD,
    P_TO_MAN,
    P_TO_QUIET,
    P_ALPHA_PSD,
    P_ALPHA_PSD_MAN,
    P_GATE_MIN,
    P_GATE_SIGMAS,
    P_VISIBLE_TIMEOUT,
    P_MAX_SPEED,
    P_COAST_AFTER,
    P_COAST_DECAY,
    P_MAN_RATE,
    P_MAN_ON,
    P_MAN_OFF,
    P_MAN_HOLD,
    P_MAN_CONFIRM,
    P_CONFIRM_HITS,
    P_CMD_IN_FILTER,
    P_REPLAY_STEP,
    P_CMD_TIMEOUT,
    P_MODEL_MAX_SPEED,
    P_MODEL_MAX_OMEGA,
    P_MODEL_ACC,
    P_MODEL_ALPHA,
    P_ACCEL_HORIZON,
    N_PARAMS,
) = range(28)

# noise accumulator indices: sums of samples and counts for position and heading
N_POS_SUM, N_POS_N, N_TH_SUM, N_TH_N = range(4)

TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always")
def _wrap(a):
    return (a + math.pi) % TWO_PI - math.pi


@numba.njit(cache=True)
def _coast(unseen0, h, after, decay):
    """(displacement factor, velocity factor) for a track unseen for unseen0, predicted h."""
    d1 = unseen0 + h - after
    if d1 <= 0.0:
        return 1.0, 1.0
    d0 = max(unseen0 - after, 0.0)
    free = min(max(after - unseen0, 0.0), h)
    e0 = math.exp(-d0 / decay)
    e1 = math.exp(-d1 / decay)
    disp = (free + decay * (e0 - e1)) / e0 / h if h > 0.0 else 1.0
    return disp, e1 / e0


@numba.njit(cache=True)
def _cmd_at(cmd_t, cmd_v, n, t, timeout):
    """(kind, forward, left, angular, next change): kind 0 unknown, 1 command, 2 expired."""
    # last command with time <= t
    lo, hi = 0, n
    while lo < hi:
        mid = (lo + hi) // 2
        if cmd_t[mid] <= t:
            lo = mid + 1
        else:
            hi = mid
    i = lo - 1
    nxt = cmd_t[i + 1] if i + 1 < n else math.inf
    if i < 0:
        return 0, 0.0, 0.0, 0.0, nxt
    expiry = cmd_t[i] + timeout
    if t >= expiry:
        return 2, 0.0, 0.0, 0.0, nxt
    return 1, cmd_v[i, 0], cmd_v[i, 1], cmd_v[i, 2], min(nxt, expiry)


@numba.njit(cache=True)
def replay(x, y, th, vx, vy, w, t0, t1, cmd_t, cmd_v, n, p):
    """Integrate a robot from t0 to t1 following its commands.

    The firmware ramp: the world-frame velocity moves toward the commanded one (robot frame, turned
    by the heading as it changes) with bounded acceleration; where no command is known the robot
    keeps its velocity, and a command older than the timeout has expired (the robot stops).
    """
    t = t0
    step = p[P_REPLAY_STEP]
    timeout = p[P_CMD_TIMEOUT]
    max_speed = p[P_MODEL_MAX_SPEED]
    max_omega = p[P_MODEL_MAX_OMEGA]
    acc = p[P_MODEL_ACC]
    alpha = p[P_MODEL_ALPHA]
    while t < t1 - 1e-9:
        kind, f, lft, ang, t_change = _cmd_at(cmd_t, cmd_v, n, t, timeout)
        h = min(step, t1 - t, max(t_change - t, 1e-6))
        if kind == 0:
            x += vx * h
            y += vy * h
            th += w * h
            t += h
            continue
        c, s = math.cos(th), math.sin(th)
        tvx = c * f - s * lft
        tvy = s * f + c * lft
        sp = math.hypot(tvx, tvy)
        if sp > max_speed:
            tvx *= max_speed / sp
            tvy *= max_speed / sp
        tw = min(max(ang, -max_omega), max_omega)
        dvx, dvy = tvx - vx, tvy - vy
        dv = math.hypot(dvx, dvy)
        lim = acc * h
        if dv > lim:
            dvx *= lim / dv
            dvy *= lim / dv
        dw = min(max(tw - w, -alpha * h), alpha * h)
        nvx, nvy, nw = vx + dvx, vy + dvy, w + dw
        x += 0.5 * (vx + nvx) * h
        y += 0.5 * (vy + nvy) * h
        th += 0.5 * (w + nw) * h
        vx, vy, w = nvx, nvy, nw
        t += h
    return x, y, th, vx, vy, w


@numba.njit(cache=True)
def combine(row, xm, pm, mu, pos, vel, acc, pos_var):
    for a in range(2):
        pos[row, a] = mu[row, 0] * xm[row, 0, a, 0] + mu[row, 1] * xm[row, 1, a, 0]
        vel[row, a] = mu[row, 0] * xm[row, 0, a, 1] + mu[row, 1] * xm[row, 1, a, 1]
        acc[row, a] = mu[row, 0] * xm[row, 0, a, 2] + mu[row, 1] * xm[row, 1, a, 2]
    v = 0.0
    for m in range(2):
        d = xm[row, m, 0, 0] - pos[row, 0]
        v += mu[row, m] * (pm[row, m, 0, 0, 0] + d * d)
    pos_var[row] = v


@numba.njit(cache=True)
def _imm_predict(row, h, q_cv, xm, pm, mu, p):
    """IMM interaction and the two models' predictions over h, for one robot."""
    p12 = 1.0 - math.exp(-p[P_TO_MAN] * h)
    p21 = 1.0 - math.exp(-p[P_TO_QUIET] * h)
    m0, m1 = mu[row, 0], mu[row, 1]
    c0 = (1.0 - p12) * m0 + p21 * m1
    c1 = p12 * m0 + (1.0 - p21) * m1
    c0 = max(c0, 1e-12)
    c1 = max(c1, 1e-12)
    # w[i][j] = P(model i before | model j after)
    w00 = (1.0 - p12) * m0 / c0
    w10 = p21 * m1 / c0
    w01 = p12 * m0 / c1
    w11 = (1.0 - p21) * m1 / c1
    x0 = np.empty((2, 3))
    p0 = np.empty((2, 3, 3))
    f = np.zeros((3, 3))
    fp = np.empty((3, 3))
    qj = p[P_JERK_PSD]
    h2 = h * h
    for a in range(2):
        for j in range(2):
            wi0 = w00 if j == 0 else w01
            wi1 = w10 if j == 0 else w11
            for d in range(3):
                x0[j, d] = wi0 * xm[row, 0, a, d] + wi1 * xm[row, 1, a, d]
            for d in range(3):
                for e in range(3):
                    s0 = (xm[row, 0, a, d] - x0[j, d]) * (xm[row, 0, a, e] - x0[j, e])
                    s1 = (xm[row, 1, a, d] - x0[j, d]) * (xm[row, 1, a, e] - x0[j, e])
                    p0[j, d, e] = wi0 * (pm[row, 0, a, d, e] + s0) + wi1 * (
                        pm[row, 1, a, d, e] + s1
                    )
        for j in range(2):
            f[:, :] = 0.0
            f[0, 0] = 1.0
            f[1, 1] = 1.0
            f[0, 1] = h
            if j == 1:
                f[0, 2] = 0.5 * h2
                f[1, 2] = h
                f[2, 2] = 1.0
            for d in range(3):
                xm[row, j, a, d] = f[d, 0] * x0[j, 0] + f[d, 1] * x0[j, 1] + f[d, 2] * x0[j, 2]
            for d in range(3):
                for e in range(3):
                    fp[d, e] = f[d, 0] * p0[j, 0, e] + f[d, 1] * p0[j, 1, e] + f[d, 2] * p0[j, 2, e]
            for d in range(3):
                for e in range(3):
                    pm[row, j, a, d, e] = (
                        fp[d, 0] * f[e, 0] + fp[d, 1] * f[e, 1] + fp[d, 2] * f[e, 2]
                    )
            if j == 0:
                pm[row, 0, a, 0, 0] += q_cv * h2 * h / 3.0
                pm[row, 0, a, 0, 1] += q_cv * h2 / 2.0
                pm[row, 0, a, 1, 0] += q_cv * h2 / 2.0
                pm[row, 0, a, 1, 1] += q_cv * h
            else:
                h3 = h2 * h
                pm[row, 1, a, 0, 0] += qj * h3 * h2 / 20.0
                pm[row, 1, a, 0, 1] += qj * h2 * h2 / 8.0
                pm[row, 1, a, 1, 0] += qj * h2 * h2 / 8.0
                pm[row, 1, a, 0, 2] += qj * h3 / 6.0
                pm[row, 1, a, 2, 0] += qj * h3 / 6.0
                pm[row, 1, a, 1, 1] += qj * h3 / 3.0
                pm[row, 1, a, 1, 2] += qj * h2 / 2.0
                pm[row, 1, a, 2, 1] += qj * h2 / 2.0
                pm[row, 1, a, 2, 2] += qj * h
    mu[row, 0] = c0 / (c0 + c1)
    mu[row, 1] = c1 / (c0 + c1)


@numba.njit(cache=True)
def correct(
    rows,
    xy,
    theta,
    t,
    xm,
    pm,
    mu,
    pos,
    vel,
    acc,
    pos_var,
    th,
    om,
    pa,
    tt,
    last_seen,
    hits,
    confirmed,
    alt_count,
    bias_a,
    man_a,
    man_a_since,
    man_a_votes,
    cmd_t,
    cmd_v,
    cmd_n,
    r_noise,
    p,
    noise_acc,
):
    """Predict each robot of `rows` to t and update it with its detection. Returns the mask of
    detections inside the gate (the others are outliers, left to the caller)."""
    k = rows.shape[0]
    ok = np.ones(k, np.bool_)
    r_pos = r_noise[0]
    r_th = r_noise[1]
    for i in range(k):
        row = rows[i]
        h = t - tt[row]
        unseen = t - last_seen[row]
        if h > 0.0:
            unseen0 = tt[row] - last_seen[row]
            px0, py0 = pos[row, 0], pos[row, 1]
            vx0, vy0 = vel[row, 0], vel[row, 1]
            commanded = cmd_n[row] > 0
            q_cv = p[P_ACCEL_PSD_CMD] if commanded else p[P_ACCEL_PSD]
            _imm_predict(row, h, q_cv, xm, pm, mu, p)
            ds, vs = _coast(unseen0, h, p[P_COAST_AFTER], p[P_COAST_DECAY])
            if vs < 1.0:
                nx, ny = px0 + vx0 * h * ds, py0 + vy0 * h * ds
                for m in range(2):
                    xm[row, m, 0, 0] = nx
                    xm[row, m, 1, 0] = ny
                    xm[row, m, 0, 1] = vx0 * vs
                    xm[row, m, 1, 1] = vy0 * vs
                    xm[row, m, 0, 2] = 0.0
                    xm[row, m, 1, 2] = 0.0
            use_cmd = commanded and p[P_CMD_IN_FILTER] > 0.0
            sth, sw = 0.0, 0.0
            if use_cmd:
                n = cmd_n[row]
                sx, sy, sth, svx, svy, sw = replay(
                    px0, py0, th[row], vx0, vy0, om[row], tt[row], t, cmd_t[row], cmd_v[row], n, p
                )
                dpx = sx - (px0 + vx0 * h)
                dpy = sy - (py0 + vy0 * h)
                for m in range(2):
                    xm[row, m, 0, 0] += dpx
                    xm[row, m, 1, 0] += dpy
                    xm[row, m, 0, 1] += svx - vx0
                    xm[row, m, 1, 1] += svy - vy0
            # heading: our commanded turn (the same replay), else a constant turn rate
            if use_cmd:
                th[row] = _wrap(sth)
                om[row] = sw
            else:
                th[row] = _wrap(th[row] + om[row] * h * ds)
                om[row] *= vs
            qa = p[P_ALPHA_PSD_MAN] if man_a[row] else p[P_ALPHA_PSD]
            a0, a1, a2 = pa[row, 0], pa[row, 1], pa[row, 2]
            pa[row, 0] = a0 + 2.0 * h * a1 + h * h * a2 + qa * h * h * h / 3.0
            pa[row, 1] = a1 + h * a2 + qa * h * h / 2.0
            pa[row, 2] = a2 + qa * h
            combine(row, xm, pm, mu, pos, vel, acc, pos_var)
            tt[row] = t
        back = min(h, 0.0)
        ix = xy[i, 0] - (pos[row, 0] + vel[row, 0] * back)
        iy = xy[i, 1] - (pos[row, 1] + vel[row, 1] * back)
        s = pos_var[row] + r_pos
        gate = max(p[P_GATE_MIN], p[P_GATE_SIGMAS] * math.sqrt(s))
        if unseen > p[P_VISIBLE_TIMEOUT]:
            gate += (unseen - p[P_VISIBLE_TIMEOUT]) * p[P_MAX_SPEED]
        if ix * ix + iy * iy > gate * gate:
            ok[i] = False
            continue
        # detection noise: quiet, slow, established tracks only
        if mu[row, 0] > 0.9 and hits[row] > 20 and math.hypot(vel[row, 0], vel[row, 1]) < 0.3:
            sample = 0.5 * (ix * ix + iy * iy) - pm[row, 0, 0, 0, 0]
            noise_acc[N_POS_SUM] += min(max(sample, 0.0), 9.0 * r_pos)
            noise_acc[N_POS_N] += 1.0
        # IMM update
        ll0 = 0.0
        ll1 = 0.0
        for m in range(2):
            ll = 0.0
            for a in range(2):
                z = xy[i, a]
                zp = xm[row, m, a, 0] + xm[row, m, a, 1] * back
                inn = z - zp
                sm = pm[row, m, a, 0, 0] + r_pos
                g0 = pm[row, m, a, 0, 0] / sm
                g1 = pm[row, m, a, 1, 0] / sm
                g2 = pm[row, m, a, 2, 0] / sm
                xm[row, m, a, 0] += g0 * inn
                xm[row, m, a, 1] += g1 * inn
                xm[row, m, a, 2] += g2 * inn
                r0 = (pm[row, m, a, 0, 0], pm[row, m, a, 0, 1], pm[row, m, a, 0, 2])
                for e in range(3):
                    pm[row, m, a, 0, e] -= g0 * r0[e]
                    pm[row, m, a, 1, e] -= g1 * r0[e]
                    pm[row, m, a, 2, e] -= g2 * r0[e]
                ll += -0.5 * (inn * inn / sm + math.log(sm))
            if m == 0:
                ll0 = ll
            else:
                ll1 = ll
        top = max(ll0, ll1)
        w0 = mu[row, 0] * math.exp(ll0 - top)
        w1 = mu[row, 1] * math.exp(ll1 - top)
        tot = w0 + w1
        w0 = min(max(w0 / tot, 1e-4), 1.0)
        w1 = min(max(w1 / tot, 1e-4), 1.0)
        mu[row, 0] = w0 / (w0 + w1)
        mu[row, 1] = w1 / (w0 + w1)
        combine(row, xm, pm, mu, pos, vel, acc, pos_var)
        # heading
        if not math.isnan(theta[i]):
            inn = _wrap(theta[i] - (th[row] + om[row] * back))
            sa = pa[row, 0] + r_th
            b = p[P_MAN_RATE]
            bias_a[row] = bias_a[row] * (1.0 - b) + b * inn
            z2 = bias_a[row] * bias_a[row] / (sa * b / (2.0 - b))
            if z2 > p[P_MAN_ON]:
                man_a_votes[row] += 1
            else:
                man_a_votes[row] = 0
            if not man_a[row] and man_a_votes[row] >= p[P_MAN_CONFIRM]:
                man_a[row] = True
                man_a_since[row] = t
            elif man_a[row] and z2 < p[P_MAN_OFF] and t - man_a_since[row] >= p[P_MAN_HOLD]:
                man_a[row] = False
            if not man_a[row] and hits[row] > 20 and abs(om[row]) < 0.5:
                noise_acc[N_TH_SUM] += min(max(inn * inn - pa[row, 0], 0.0), 9.0 * r_th)
                noise_acc[N_TH_N] += 1.0
            kp = pa[row, 0] / sa
            kv = pa[row, 1] / sa
            th[row] = _wrap(th[row] + kp * inn)
            om[row] += kv * inn
            a0, a1, a2 = pa[row, 0], pa[row, 1], pa[row, 2]
            pa[row, 0] = a0 * (1.0 - kp)
            pa[row, 1] = a1 * (1.0 - kp)
            pa[row, 2] = a2 - kv * a1
        # book-keeping: a hit per distinct frame
        if t > last_seen[row] + 1e-4:
            hits[row] += 1
        last_seen[row] = max(last_seen[row], t)
        alt_count[row] = 0
        if hits[row] >= p[P_CONFIRM_HITS]:
            confirmed[row] = True
    return ok


@numba.njit(cache=True)
def predict(rows, t, pos, vel, acc, th, om, tt, last_seen, cmd_t, cmd_v, cmd_n, p):
    """(pos, theta, vel, omega) of `rows` at t, the filters unchanged (see RobotBank.predict)."""
    k = rows.shape[0]
    out_pos = np.empty((k, 2))
    out_vel = np.empty((k, 2))
    out_th = np.empty(k)
    out_om = np.empty(k)
    for i in range(k):
        row = rows[i]
        h = t - tt[row]
        if h < 0.0:  # before the state: constant velocity back (a late question)
            for a in range(2):
                out_pos[i, a] = pos[row, a] + vel[row, a] * h
                out_vel[i, a] = vel[row, a]
            out_th[i] = _wrap(th[row] + om[row] * h)
            out_om[i] = om[row]
            continue
        unseen0 = tt[row] - last_seen[row]
        if cmd_n[row] > 0 and h > 0.0:
            x, y, a, vx, vy, w = replay(
                pos[row, 0],
                pos[row, 1],
                th[row],
                vel[row, 0],
                vel[row, 1],
                om[row],
                tt[row],
                t,
                cmd_t[row],
                cmd_v[row],
                cmd_n[row],
                p,
            )
            out_pos[i, 0], out_pos[i, 1] = x, y
            out_vel[i, 0], out_vel[i, 1] = vx, vy
            out_th[i] = _wrap(a)
            out_om[i] = w
            continue
        ds, vs = _coast(unseen0, h, p[P_COAST_AFTER], p[P_COAST_DECAY])
        ha = min(h, p[P_ACCEL_HORIZON]) if unseen0 < p[P_VISIBLE_TIMEOUT] else 0.0
        for a in range(2):
            out_pos[i, a] = pos[row, a] + vel[row, a] * h * ds + 0.5 * acc[row, a] * ha * ha
            out_vel[i, a] = vel[row, a] * vs + acc[row, a] * ha
        out_th[i] = _wrap(th[row] + om[row] * h * ds)
        out_om[i] = om[row] * vs
    return out_pos, out_th, out_vel, out_om
