"""Per-sub-step ball interactions, compiled with numba: carpet, dribblers, kickers, touches.

These run between MuJoCo sub-steps on views of MjData's arrays (qpos, qvel, xfrc_applied), so
the interaction of the ball with the carpet and with the robots' dribblers and kickers costs a
few microseconds per sub-step. The models are those of ball_ground.py (see there for the why).

Parameter vector `p` (float64), by index:
"""

from __future__ import annotations

import math

import numba
import numpy as np

from smallsize.sim.ball_ground import GRAVITY, BallGroundParams
from smallsize.sim.mj_native import step_native, swap_word

# Indices into the parameter vector.
ACC_SLIDE, ACC_ROLL, DXY_FIRST, DXY_OTHER, DZ, MIN_HOP = 0, 1, 2, 3, 4, 5
MASS, INERTIA, RADIUS, NEAR, WALL_X, WALL_Y, KICK_REACH, ROBOT_RADIUS, ROBOT_HEIGHT = (
    6,
    7,
    8,
    9,
    10,
    11,
    12,
    13,
    14,
)
N_PARAMS = 15
# Indices into the state vector: airborne (0/1), hop count since the last kick or landing.
AIRBORNE, HOP = 0, 1
# Touch bits per robot.
TOUCH_CONTACT, TOUCH_DRIBBLE, TOUCH_KICK, TOUCH_CHIP = 1, 2, 4, 8


def pack_params(
    ground: BallGroundParams,
    mass: float,
    inertia: float,
    radius: float,
    near: float,
    wall_x: float,
    wall_y: float,
    kick_reach: float,
    robot_radius: float,
    robot_height: float,
) -> np.ndarray:
    p = np.zeros(N_PARAMS)
    p[ACC_SLIDE], p[ACC_ROLL] = ground.acc_slide, ground.acc_roll
    p[DXY_FIRST], p[DXY_OTHER], p[DZ] = (
        ground.damping_xy_first_hop,
        ground.damping_xy_other_hops,
        ground.damping_z,
    )
    p[MIN_HOP] = ground.min_hop_height
    p[MASS], p[INERTIA], p[RADIUS] = mass, inertia, radius
    p[NEAR], p[WALL_X], p[WALL_Y], p[KICK_REACH] = near, wall_x, wall_y, kick_reach
    p[ROBOT_RADIUS], p[ROBOT_HEIGHT] = robot_radius, robot_height
    return p


@numba.njit(cache=True)
def omega_world(qpos, qvel, bq, bv):
    """The ball's angular velocity in the world frame (MuJoCo keeps it in the body frame)."""
    w, x, y, z = qpos[bq + 3], qpos[bq + 4], qpos[bq + 5], qpos[bq + 6]
    lx, ly, lz = qvel[bv + 3], qvel[bv + 4], qvel[bv + 5]
    # v' = v + 2w (q x v) + 2 q x (q x v), q = (x, y, z)
    cx = y * lz - z * ly
    cy = z * lx - x * lz
    cz = x * ly - y * lx
    ox = lx + 2.0 * (w * cx + y * cz - z * cy)
    oy = ly + 2.0 * (w * cy + z * cx - x * cz)
    oz = lz + 2.0 * (w * cz + x * cy - y * cx)
    return ox, oy, oz


@numba.njit(cache=True)
def set_omega_world(qpos, qvel, bq, bv, ox, oy, oz):
    """Reset the sphere's (invisible) orientation so body and world frames agree, then set spin."""
    qpos[bq + 3] = 1.0
    qpos[bq + 4] = 0.0
    qpos[bq + 5] = 0.0
    qpos[bq + 6] = 0.0
    qvel[bv + 3] = ox
    qvel[bv + 4] = oy
    qvel[bv + 5] = oz


@numba.njit(cache=True)
def _ground_force(qpos, qvel, xfrc, bq, bv, bb, p, h):
    """Apply the carpet's force for the current regime; return how long the regime lasts."""
    m, inertia, r = p[MASS], p[INERTIA], p[RADIUS]
    vx, vy = qvel[bv], qvel[bv + 1]
    ox, oy, oz = omega_world(qpos, qvel, bq, bv)
    set_omega_world(qpos, qvel, bq, bv, ox, oy, oz)
    ux, uy = vx - r * oy, vy + r * ox
    u = math.hypot(ux, uy)
    slip_decay = p[ACC_SLIDE] * (1.0 + m * r * r / inertia)
    xfrc[bb, 2] = m * GRAVITY  # the carpet carries the ball's weight
    xfrc[bb, 5] = 0.0
    if u > slip_decay * h * 0.5:
        fx, fy = -m * p[ACC_SLIDE] * ux / u, -m * p[ACC_SLIDE] * uy / u
        xfrc[bb, 0], xfrc[bb, 1] = fx, fy
        xfrc[bb, 3], xfrc[bb, 4] = r * fy, -r * fx  # friction at the contact point (0, 0, -r)
        return u / slip_decay
    if u > 1e-9:
        # Slipping ends within this sub-step: the ball rolls from here on.
        ox, oy = -vy / r, vx / r
        set_omega_world(qpos, qvel, bq, bv, ox, oy, oz)
    speed = math.hypot(vx, vy)
    if speed < p[ACC_ROLL] * h * 2.0:
        qvel[bv], qvel[bv + 1] = 0.0, 0.0
        set_omega_world(qpos, qvel, bq, bv, 0.0, 0.0, 0.0)
        xfrc[bb, 0], xfrc[bb, 1], xfrc[bb, 3], xfrc[bb, 4] = 0.0, 0.0, 0.0, 0.0
        return 1e9
    ax, ay = -p[ACC_ROLL] * vx / speed, -p[ACC_ROLL] * vy / speed
    xfrc[bb, 0], xfrc[bb, 1] = m * ax, m * ay
    # Keep rolling: the spin slows with the ball (dw_y = dv_x / r, dw_x = -dv_y / r).
    xfrc[bb, 3], xfrc[bb, 4] = inertia * (-ay / r), inertia * (ax / r)
    return speed / p[ACC_ROLL]


@numba.njit(cache=True)
def _near_something(qpos, bq, robot_q, present, p):
    bx, by = qpos[bq], qpos[bq + 1]
    if abs(bx) > p[WALL_X] - p[NEAR] or abs(by) > p[WALL_Y] - p[NEAR]:
        return True
    lim = (p[NEAR] + p[ROBOT_RADIUS]) ** 2
    for i in range(robot_q.shape[0]):
        if present[i]:
            dx, dy = qpos[robot_q[i]] - bx, qpos[robot_q[i] + 1] - by
            if dx * dx + dy * dy < lim:
                return True
    return False


@numba.njit(cache=True)
def before_substeps(
    qpos,
    qvel,
    xfrc,
    bq,
    bv,
    bb,
    robot_q,
    robot_v,
    present,
    face,
    face_half,
    drib_force,
    drib_on,
    kick_speed,
    kick_angle,
    state,
    p,
    h,
    left,
    touch,
    touch_speed,
):
    """Set the forces for the next run of sub-steps; return how many sub-steps it may last.

    Fires armed kickers (kick_speed[i] > 0 is cleared once fired) and pulls dribbled balls.
    """
    r = p[RADIUS]
    careful = state[AIRBORNE] > 0 or _near_something(qpos, bq, robot_q, present, p)
    xfrc[bb, 0], xfrc[bb, 1], xfrc[bb, 2] = 0.0, 0.0, 0.0
    xfrc[bb, 3], xfrc[bb, 4], xfrc[bb, 5] = 0.0, 0.0, 0.0
    if careful:
        bx, by, bz = qpos[bq], qpos[bq + 1], qpos[bq + 2]
        for i in range(robot_q.shape[0]):
            if not present[i] or bz > 0.1:
                continue
            rq = robot_q[i]
            c, s = math.cos(qpos[rq + 2]), math.sin(qpos[rq + 2])
            dx, dy = bx - qpos[rq], by - qpos[rq + 1]
            fwd, lat = c * dx + s * dy, -s * dx + c * dy
            touching = face[i] + r
            if not (touching - 0.01 < fwd < touching + p[KICK_REACH] and abs(lat) < face_half[i]):
                continue
            rv = robot_v[i]
            rel_normal = (qvel[bv] - qvel[rv]) * c + (qvel[bv + 1] - qvel[rv + 1]) * s
            if kick_speed[i] > 0 and rel_normal > -0.05:
                # The kicker adds its impulse on top of what the face contact already did.
                ca, sa = math.cos(kick_angle[i]), math.sin(kick_angle[i])
                qvel[bv] += kick_speed[i] * ca * c
                qvel[bv + 1] += kick_speed[i] * ca * s
                qvel[bv + 2] += kick_speed[i] * sa
                if kick_angle[i] > 0:
                    state[AIRBORNE] = 1.0
                    touch[i] |= TOUCH_CHIP
                else:
                    touch[i] |= TOUCH_KICK
                state[HOP] = 0.0
                touch_speed[i] = math.sqrt(qvel[bv] ** 2 + qvel[bv + 1] ** 2 + qvel[bv + 2] ** 2)
                kick_speed[i] = 0.0
                continue
            if drib_on[i] and bz < r + 0.01:
                # A capped spring-damper toward the face centre: past the cap the ball slips.
                hold = face[i] + r - 0.002
                tx, ty = qpos[rq] + hold * c, qpos[rq + 1] + hold * s
                w = qvel[rv + 2]
                vpx, vpy = qvel[rv] - w * hold * s, qvel[rv + 1] + w * hold * c
                fx = p[MASS] * (400.0 * (tx - bx) + 40.0 * (vpx - qvel[bv]))
                fy = p[MASS] * (400.0 * (ty - by) + 40.0 * (vpy - qvel[bv + 1]))
                mag = math.hypot(fx, fy)
                if mag > drib_force[i]:
                    fx *= drib_force[i] / mag
                    fy *= drib_force[i] / mag
                xfrc[bb, 0] += fx
                xfrc[bb, 1] += fy
                # A held ball rolls with the robot: no sliding spin left over.
                set_omega_world(qpos, qvel, bq, bv, -qvel[bv + 1] / r, qvel[bv] / r, 0.0)
                touch[i] |= TOUCH_DRIBBLE
    if state[AIRBORNE] > 0:
        z, vz = qpos[bq + 2], qvel[bv + 2]
        t_down = (vz + math.sqrt(vz * vz + 2.0 * GRAVITY * max(z - r, 0.0))) / GRAVITY
        if careful:
            return 1
        return max(1, min(left, int(t_down / h)))
    fx, fy, tx, ty = xfrc[bb, 0], xfrc[bb, 1], xfrc[bb, 3], xfrc[bb, 4]
    duration = _ground_force(qpos, qvel, xfrc, bq, bv, bb, p, h)
    # Dribbler pull comes on top of the carpet's force.
    xfrc[bb, 0] += fx
    xfrc[bb, 1] += fy
    xfrc[bb, 3] += tx
    xfrc[bb, 4] += ty
    if careful:
        return 1
    steps = duration / h
    if steps >= left:
        return left
    return max(1, int(steps))


@numba.njit(cache=True)
def after_substeps(qpos, qvel, bq, bv, robot_q, present, face, face_half, state, p, h, touch):
    """Landings and hops, the carpet's support, and which robots touch the ball now."""
    r = p[RADIUS]
    z, vz = qpos[bq + 2], qvel[bv + 2]
    if state[AIRBORNE] > 0:
        if vz < 0 and z <= r + abs(vz) * h * 0.5 + 1e-5:
            keep = p[DXY_FIRST] if state[HOP] == 0 else p[DXY_OTHER]
            vz_out = -p[DZ] * vz
            state[HOP] += 1.0
            qpos[bq + 2] = r
            qvel[bv] *= keep
            qvel[bv + 1] *= keep
            if vz_out * vz_out / (2.0 * GRAVITY) >= p[MIN_HOP]:
                qvel[bv + 2] = vz_out
            else:
                qvel[bv + 2] = 0.0
                state[AIRBORNE] = 0.0
            # After a hop the ball rolls (the fixed-loss model folds the spin-up in).
            set_omega_world(qpos, qvel, bq, bv, -qvel[bv + 1] / r, qvel[bv] / r, 0.0)
    elif vz > 0.05:
        state[AIRBORNE] = 1.0  # thrown up by a robot's edge or a collision
        state[HOP] = 0.0
    else:
        qpos[bq + 2] = r
        qvel[bv + 2] = 0.0
    bx, by, bz = qpos[bq], qpos[bq + 1], qpos[bq + 2]
    reach = p[ROBOT_RADIUS] + r + 0.002
    for i in range(robot_q.shape[0]):
        if not present[i] or bz > p[ROBOT_HEIGHT] + r:
            continue
        rq = robot_q[i]
        dx, dy = bx - qpos[rq], by - qpos[rq + 1]
        if dx * dx + dy * dy > reach * reach:
            continue
        c, s = math.cos(qpos[rq + 2]), math.sin(qpos[rq + 2])
        fwd, lat = c * dx + s * dy, -s * dx + c * dy
        # Within reach of the round part, or against the flat face.
        if fwd <= face[i] or (fwd - face[i] <= r + 0.002 and abs(lat) <= face_half[i] + r):
            touch[i] |= TOUCH_CONTACT


# Rows of the per-robot integer table of `frame_substeps` (ROBOT_INT_ROWS, N).
RI_Q, RI_V, RI_HULL, RI_BODY = 0, 1, 2, 3
ROBOT_INT_ROWS = 4
# Rows of the per-robot float table (ROBOT_FLOAT_ROWS, N).
RF_FACE, RF_FACE_HALF, RF_DRIB_FORCE, RF_HULL_RADIUS = 0, 1, 2, 3
ROBOT_FLOAT_ROWS = 4
# Entries of the integer index vector of `frame_substeps`.
(
    IX_STEP_FN,  # address of mj_step (mj_native.MJ_STEP)
    IX_MODEL,  # address of the mjModel
    IX_DATA,  # address of the mjData
    IX_BALL_Q,
    IX_BALL_V,
    IX_BALL_BODY,
    IX_BALL_GEOM,
    IX_HULL_NEAR_TYPE,  # contype / conaffinity of a hull that may touch a wall
    IX_HULL_NEAR_AFF,
    IX_HULL_FAR_TYPE,  # ... and of one that cannot in this frame
    IX_HULL_FAR_AFF,
    IX_BALL_NEAR_TYPE,
    IX_BALL_NEAR_AFF,
    IX_BALL_FAR_TYPE,
    IX_BALL_FAR_AFF,
    IX_FACE_TYPE,  # contype / conaffinity of a robot's face mesh (the robot body's other geom)
    IX_FACE_AFF,
    IX_TIME_CB,  # address of MuJoCo's mjcb_time pointer (mj_native.MJCB_TIME), 0 if unknown
) = range(18)
N_INDEX = 18
# A body farther than this from every wall, beyond three times what its speed covers in a
# frame, cannot reach a wall during the frame (m): it would take some 36 m/s.
WALL_GUARD = 0.6
# Two bodies (robots, or a robot and the ball) farther apart than this, beyond three times what
# their speeds (the ball's with the strongest armed kick) cover in a frame, cannot touch during
# the frame (m, between their outlines in the plane): it would take some 18 m/s between them.
PAIR_GUARD = 0.3


@numba.njit(cache=True)
def _wall_clearance(x, y, walls):
    """Distance from (x, y) to the nearest wall box (rows x_min, x_max, y_min, y_max); 0 inside."""
    best = 1e18
    for k in range(walls.shape[0]):
        dx = max(walls[k, 0] - x, 0.0, x - walls[k, 1])
        dy = max(walls[k, 2] - y, 0.0, y - walls[k, 3])
        best = min(best, math.sqrt(dx * dx + dy * dy))
    return best


@numba.njit(cache=True)
def set_wall_filters(
    qpos,
    qvel,
    idx,
    ri,
    rf,
    p,
    walls,
    frame_dt,
    kick_max,
    contype,
    conaff,
    body_type,
    body_aff,
    far_ok,
):
    """Collision groups for this frame: the hull of each robot, and the ball, that cannot reach
    a wall during it switch to their far groups (the same contacts with robots and faces, no
    wall tests); the others, and all when far_ok is False, keep the groups of the compiled
    model. contype ... body_aff: MjModel's geom_contype, geom_conaffinity, body_contype and
    body_conaffinity. Returns how many geoms are switched."""
    switched = 0
    for i in range(ri.shape[1]):
        q, v, g = ri[RI_Q, i], ri[RI_V, i], ri[RI_HULL, i]
        speed = math.hypot(qvel[v], qvel[v + 1])
        clear = _wall_clearance(qpos[q], qpos[q + 1], walls) - rf[RF_HULL_RADIUS, i]
        if far_ok and clear > WALL_GUARD + 3.0 * frame_dt * speed:
            contype[g], conaff[g] = idx[IX_HULL_FAR_TYPE], idx[IX_HULL_FAR_AFF]
            switched += 1
        else:
            contype[g], conaff[g] = idx[IX_HULL_NEAR_TYPE], idx[IX_HULL_NEAR_AFF]
        b = ri[RI_BODY, i]
        body_type[b] = contype[g] | idx[IX_FACE_TYPE]
        body_aff[b] = conaff[g] | idx[IX_FACE_AFF]
    bq, bv, g = idx[IX_BALL_Q], idx[IX_BALL_V], idx[IX_BALL_GEOM]
    speed = math.sqrt(qvel[bv] ** 2 + qvel[bv + 1] ** 2 + qvel[bv + 2] ** 2) + kick_max
    clear = _wall_clearance(qpos[bq], qpos[bq + 1], walls) - p[RADIUS]
    if far_ok and clear > WALL_GUARD + 3.0 * frame_dt * speed:
        contype[g], conaff[g] = idx[IX_BALL_FAR_TYPE], idx[IX_BALL_FAR_AFF]
        switched += 1
    else:
        contype[g], conaff[g] = idx[IX_BALL_NEAR_TYPE], idx[IX_BALL_NEAR_AFF]
    body_type[idx[IX_BALL_BODY]], body_aff[idx[IX_BALL_BODY]] = contype[g], conaff[g]
    return switched


@numba.njit(cache=True)
def isolate_bodies(qpos, qvel, idx, ri, rf, p, walls, frame_dt, kick_max, body_type, body_aff):
    """Take out of MuJoCo's broad phase, for this frame, each robot and the ball that can touch
    nothing during it: far from every wall (set_wall_filters' test) and from every other body
    (PAIR_GUARD beyond what the speeds cover). Such a body would give no contact, so MuJoCo
    finds the same contacts in the same order, with fewer bodies to sort and pair.
    set_wall_filters(..., False) puts the compiled body groups back. body_type, body_aff:
    MjModel's body_contype and body_conaffinity. Returns how many bodies are taken out."""
    n = ri.shape[1]
    x = np.empty(n + 1)
    y = np.empty(n + 1)
    radius = np.empty(n + 1)
    reach = np.empty(n + 1)  # 3 frames' travel at this body's speed
    lone = np.empty(n + 1, np.bool_)
    for i in range(n + 1):
        if i < n:
            q, v = ri[RI_Q, i], ri[RI_V, i]
            speed = math.hypot(qvel[v], qvel[v + 1])
            radius[i] = rf[RF_HULL_RADIUS, i]
        else:
            q, v = idx[IX_BALL_Q], idx[IX_BALL_V]
            speed = math.sqrt(qvel[v] ** 2 + qvel[v + 1] ** 2 + qvel[v + 2] ** 2) + kick_max
            radius[i] = p[RADIUS]
        x[i], y[i] = qpos[q], qpos[q + 1]
        reach[i] = 3.0 * frame_dt * speed
        clear = _wall_clearance(x[i], y[i], walls) - radius[i]
        lone[i] = clear > WALL_GUARD + reach[i]
    for i in range(n + 1):
        for j in range(i + 1, n + 1):
            if not (lone[i] or lone[j]):
                continue
            gap = math.hypot(x[i] - x[j], y[i] - y[j]) - radius[i] - radius[j]
            if gap <= PAIR_GUARD + reach[i] + reach[j]:
                lone[i] = False
                lone[j] = False
    out = 0
    for i in range(n + 1):
        if lone[i]:
            b = ri[RI_BODY, i] if i < n else idx[IX_BALL_BODY]
            body_type[b], body_aff[b] = 0, 0
            out += 1
    return out


@numba.njit(cache=True)
def frame_substeps(
    qpos,
    qvel,
    xfrc,
    idx,
    ri,
    rf,
    present,
    drib_on,
    kick_speed,
    kick_angle,
    state,
    p,
    walls,
    contype,
    conaff,
    body_type,
    body_aff,
    h,
    substeps,
    t,
):
    """One frame of sub-steps, all compiled: the same runs of before_substeps, mj_step and
    after_substeps as Physics' Python loop, with mj_step called directly (mj_native). The
    robots and the ball that cannot reach a wall in this frame skip MuJoCo's wall tests
    (set_wall_filters), those that can touch nothing skip the broad phase (isolate_bodies); the
    compiled model's groups are back when it returns. MuJoCo's profiling timer is off during
    the sub-steps (mj_native.MJCB_TIME). Returns (touch bits (N,), kick speeds (N,), time
    after the frame)."""
    n = ri.shape[1]
    touch = np.zeros(n, np.int64)
    touch_speed = np.zeros(n)
    kick_max = 0.0
    for i in range(n):
        kick_max = max(kick_max, kick_speed[i])
    set_wall_filters(
        qpos,
        qvel,
        idx,
        ri,
        rf,
        p,
        walls,
        h * substeps,
        kick_max,
        contype,
        conaff,
        body_type,
        body_aff,
        True,
    )
    isolate_bodies(qpos, qvel, idx, ri, rf, p, walls, h * substeps, kick_max, body_type, body_aff)
    robot_q, robot_v = ri[RI_Q], ri[RI_V]
    face, face_half, drib_force = rf[RF_FACE], rf[RF_FACE_HALF], rf[RF_DRIB_FORCE]
    bq, bv, bb = idx[IX_BALL_Q], idx[IX_BALL_V], idx[IX_BALL_BODY]
    fn, model, data = idx[IX_STEP_FN], idx[IX_MODEL], idx[IX_DATA]
    timer = idx[IX_TIME_CB]
    saved_timer = swap_word(timer, 0) if timer != 0 else 0
    left = substeps
    while left > 0:
        k = before_substeps(
            qpos,
            qvel,
            xfrc,
            bq,
            bv,
            bb,
            robot_q,
            robot_v,
            present,
            face,
            face_half,
            drib_force,
            drib_on,
            kick_speed,
            kick_angle,
            state,
            p,
            h,
            left,
            touch,
            touch_speed,
        )
        for _ in range(k):
            step_native(fn, model, data)
        after_substeps(qpos, qvel, bq, bv, robot_q, present, face, face_half, state, p, h, touch)
        left -= k
        t += k * h
    if timer != 0:
        swap_word(timer, saved_timer)
    for j in range(6):
        xfrc[bb, j] = 0.0
    set_wall_filters(
        qpos,
        qvel,
        idx,
        ri,
        rf,
        p,
        walls,
        h * substeps,
        kick_max,
        contype,
        conaff,
        body_type,
        body_aff,
        False,
    )
    return touch, touch_speed, t
