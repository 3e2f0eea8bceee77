"""Pass evaluation fields: one frame's evaluation for all supporters, Division A 11 v 11.

    python bench/evaluation.py [--frames N] [--naive-every K] [--seed S]
    smallsize bench evaluation

- pass_field_ms_div_a (median; _p90): `SupportPlanner.plan` for 4 supporters, every pass kind
  (one-touch, receive-turn-shoot, the two chip variants, header) on the whole field at 10 cm
  (10 800 points), 11 robots a side, on one core. The receiver-independent part (free angle b,
  pass times, lanes, scores) is computed once per frame; each supporter adds its reach and the
  discount around the others. base_field_ms: that shared part alone.
- naive_ratio: the same evaluation as a plain per-point Python loop (math module, no numpy per
  point), timed on every K-th grid point and scaled to the whole grid, divided by ours. The
  naive values are checked against the kernel's (naive_max_abs_diff).
- aim_solve_us: one `skills.one_touch_aim.solve_heading` (the aiming skill's bisection), when
  that module is there.

Targets (issue 7): pass_field_ms_div_a <= 4, naive_ratio >= 50, aim_solve_us <= 20. The
*_ms_* figures are wall-clock, *_cpu_ms_* the same calls' CPU time; load_average_1min says how
busy the machine was (other processes on the same cores slow every figure down).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import time
from typing import Any

import _common
import numpy as np

from smallsize.evaluation.pass_fields import (
    KINDS,
    PassFieldParams,
    Workspace,
    field_grid,
    world_pass_field,
)
from smallsize.evaluation.pass_time import (
    C_D1,
    C_DHEAD,
    C_DROLL,
    C_DSTOP,
    C_SDN,
    C_SUP,
    C_T1,
    C_THEAD,
    C_TROLL,
    C_VROLL,
    C_VXY,
    chip_table,
)
from smallsize.evaluation.supporters import SupportPlanner
from smallsize.geom import FieldGeometry
from smallsize.world.state import BallState, RobotState, WorldState

TARGETS = {"pass_field_ms_div_a": 4.0, "naive_ratio": 50.0, "aim_solve_us": 20.0}
SUPPORTERS = (6, 7, 8, 9)


def _robot(rid: int, x: float, y: float) -> RobotState:
    return RobotState(rid, np.array([x, y], float), 0.0, np.zeros(2), 0.0)


def make_world(rng: np.random.Generator, t: float = 0.0, frame: int = 0) -> WorldState:
    """A Division A attack: keeper, four defenders, the passer on the ball, four supporters and
    one more of ours; eleven of theirs spread over their half and midfield."""
    f = FieldGeometry.division_a()
    ball = np.array([0.5, -1.0])
    ours = [
        _robot(0, -5.8, 0.0),
        _robot(1, -4.0, 1.5),
        _robot(2, -4.0, -1.5),
        _robot(3, -2.5, 2.5),
        _robot(4, -2.5, -2.5),
        _robot(5, ball[0] - 0.1, ball[1]),  # the passer
        _robot(6, 2.0, 2.5),
        _robot(7, 3.5, -2.5),
        _robot(8, 1.0, 1.0),
        _robot(9, 4.0, 1.0),
        _robot(10, -1.0, 0.0),
    ]
    theirs = [_robot(0, 5.8, 0.0)] + [
        _robot(i, *rng.uniform((-1.0, -4.0), (5.0, 4.0))) for i in range(1, 11)
    ]
    return WorldState(
        t=t,
        field=f,
        ball=BallState(np.array([ball[0], ball[1], f.ball_radius]), np.zeros(3)),
        ours=tuple(ours),
        theirs=tuple(theirs),
        frame_number=frame,
    )


def _jitter(world: WorldState, rng: np.random.Generator, frame: int) -> WorldState:
    def move(r: RobotState) -> RobotState:
        return RobotState(r.robot_id, r.pos + rng.normal(0, 0.02, 2), r.heading, r.vel, 0.0)

    return WorldState(
        t=frame / 60.0,
        field=world.field,
        ball=world.ball,
        ours=tuple(move(r) for r in world.ours),
        theirs=tuple(move(r) for r in world.theirs),
        frame_number=frame,
    )


# ----- the plain per-point Python loop ----------------------------------------------------------


def _flat_time(s, v0, a_s, a_r, ks):
    if s <= 0:
        return 0.0
    v1 = ks * v0
    s1 = (v0 * v0 - v1 * v1) / (2 * a_s)
    if s <= s1:
        return (v0 - math.sqrt(max(v0 * v0 - 2 * a_s * s, 0.0))) / a_s
    disc = v1 * v1 - 2 * a_r * (s - s1)
    if disc < 0:
        return math.inf
    return (v0 - v1) / a_s + (v1 - math.sqrt(disc)) / a_r


def _flat_speed(s, v0, a_s, a_r, ks):
    v1 = ks * v0
    s1 = (v0 * v0 - v1 * v1) / (2 * a_s)
    if s <= s1:
        return math.sqrt(max(v0 * v0 - 2 * a_s * s, 0.0))
    return math.sqrt(max(v1 * v1 - 2 * a_r * (s - s1), 0.0))


def _kick(s, va, a_s, a_r, ks):
    v0 = math.sqrt(va * va + 2 * a_s * s)
    if va >= ks * v0:
        return v0
    return math.sqrt((va * va + 2 * a_r * s) / (ks * ks + a_r * (1 - ks * ks) / a_s))


def _reach(t, react, acc, vmax):
    te = t - react
    if te <= 0:
        return 0.0
    if te <= vmax / acc:
        return 0.5 * acc * te * te
    return vmax * te - 0.5 * vmax * vmax / acc


def _free_angle(px, py, posts, obstacles, r):
    """Widest free interval toward the goal at +x (angles), obstacles as circles."""
    (ax, ay), (bx, by) = posts
    if ax - px <= 1e-9:
        return 0.0, 0.0
    lo, hi = math.atan2(ay - py, ax - px), math.atan2(by - py, bx - px)
    lo, hi = min(lo, hi), max(lo, hi)
    shadows = []
    for ox, oy in obstacles:
        dx, dy = ox - px, oy - py
        d = math.hypot(dx, dy)
        if d <= r:
            return 0.0, 0.0
        if dx + r <= 0 or dx - r >= ax - px:
            continue
        c, half = math.atan2(dy, dx), math.asin(r / d)
        shadows.append((c - half, c + half))
    shadows.sort()
    best, cursor = (lo, lo), lo
    for s, e in shadows:
        if s > cursor and min(s, hi) - cursor > best[1] - best[0]:
            best = (cursor, min(s, hi))
        cursor = max(cursor, e)
    if hi - cursor > best[1] - best[0]:
        best = (cursor, hi)
    return best if best[1] > best[0] else (0.0, 0.0)


def naive_scores(points, ball, field, opponents, mates, p: PassFieldParams) -> np.ndarray:
    """(n, len(KINDS)) scores, one point at a time in plain Python."""
    bm, hl, hw = field.ball_model, field.half_length, field.half_width
    a_s, a_r, ks = abs(bm.acc_slide), abs(bm.acc_roll), bm.k_switch
    table = chip_table(
        bm,
        field.chip_model,
        p.chip_angle_deg,
        p.chip_min_speed,
        p.chip_max_speed,
        p.chip_rows,
        p.robot_height + p.ball_radius + p.clear_margin,
        p.robot_height / 2,
        p.ball_radius,
        p.min_hop_height,
    ).rows.tolist()
    heads = [row for row in table if row[C_DHEAD] == row[C_DHEAD]]
    posts = [tuple(v) for v in field.goal_posts(False)]
    shot_obs = [tuple(o) for o in opponents] + [tuple(m) for m in mates]
    lanes = [(ox, oy, 1.0) for ox, oy in opponents] + [(mx, my, 0.0) for mx, my in mates]
    bx, by = float(ball[0]), float(ball[1])
    rad = p.robot_radius + p.ball_radius
    out = np.zeros((len(points), len(KINDS)))

    def kc(c):
        if c <= p.k_max:
            return min(c / p.k_full, 1.0)
        return max(0.0, 1.0 - (c - p.k_max) / p.k_fall)

    def blocked(lo, hi, t_hi, time_at, perp, sstar, r, grow):
        if hi < lo:
            return False
        if not grow:
            return math.hypot(perp, min(max(sstar, lo), hi) - sstar) < r
        g_max = r + min(_reach(t_hi, p.opp_react, p.opp_acc, p.opp_speed), p.opp_reach_cap)
        if g_max <= perp:
            return False
        w = math.sqrt(g_max * g_max - perp * perp)
        end_counts = sstar + w >= hi
        lo, hi = max(lo, sstar - w), min(hi, sstar + w)
        if hi < lo:
            return False
        sa = max(sstar, lo) if sstar <= hi else hi
        if hi - sa < 1e-6:
            samples = (sa,)
        else:
            samples = (sa, 0.5 * (sa + hi), hi) if end_counts else (sa, 0.5 * (sa + hi))
        for s in samples:
            g = min(_reach(time_at(s), p.opp_react, p.opp_acc, p.opp_speed), p.opp_reach_cap)
            if math.hypot(perp, s - sstar) < r + g:
                return True
        return False

    for i, (px, py) in enumerate(points.tolist()):
        length = math.hypot(px - bx, py - by)
        if not (abs(px) <= hl - p.field_inset and abs(py) <= hw - p.field_inset):
            continue
        if length < p.min_pass_length:
            continue
        if abs(py) < field.penalty_area_width / 2 + p.area_margin and (
            abs(px) > hl - field.penalty_area_depth - p.area_margin
        ):
            continue
        lo, hi = _free_angle(px, py, posts, shot_obs, p.robot_radius)
        b = hi - lo
        if b <= 0:
            continue
        mid = 0.5 * (lo + hi)
        shot = (posts[0][0] - px) / math.cos(mid)
        ux, uy = (px - bx) / length, (py - by) / length
        c = math.acos(max(-1.0, min(1.0, -(ux * math.cos(mid) + uy * math.sin(mid)))))
        t_shot = _flat_time(shot, p.shot_speed, a_s, a_r, ks)
        if t_shot == math.inf:
            continue
        th = c
        w, al = p.turn_rate, p.turn_acc
        turn = 2 * math.sqrt(th / al) if th <= w * w / al else th / w + w / al
        turn += p.receive_time
        v_fast = min(_kick(length, p.one_touch_arrival, a_s, a_r, ks), p.max_kick_speed)
        v_slow = min(_kick(length, p.receive_arrival, a_s, a_r, ks), p.max_kick_speed)
        t_fast = _flat_time(length, v_fast, a_s, a_r, ks)
        t_slow = _flat_time(length, v_slow, a_s, a_r, ks)
        ok_fast = (
            t_fast < math.inf
            and (
                _flat_speed(length, v_fast, a_s, a_r, ks)
                if v_fast >= p.max_kick_speed
                else p.one_touch_arrival
            )
            >= p.min_arrival_speed
        )
        ok_slow = (
            t_slow < math.inf
            and (
                _flat_speed(length, v_slow, a_s, a_r, ks)
                if v_slow >= p.max_kick_speed
                else p.receive_arrival
            )
            >= p.min_arrival_speed
        )
        rows = [row for row in table if row[C_DROLL] <= length]
        chip = rows[-1] if rows else None
        t_chip = math.inf
        if chip is not None:
            vend2 = chip[C_VROLL] ** 2 - 2 * a_r * (length - chip[C_DROLL])
            if chip[C_DSTOP] <= length or vend2 < p.min_arrival_speed**2:
                chip = None
            else:
                t_chip = chip[C_TROLL] + _flat_time(
                    length - chip[C_DROLL], chip[C_VROLL], a_s, a_r, 1.0
                )
        head = None
        for j in range(len(heads) - 1):
            if heads[j][C_DHEAD] <= length < heads[j + 1][C_DHEAD] or (
                heads[j][C_DHEAD] <= length and heads[j + 1][C_DHEAD] == length
            ):
                f = (length - heads[j][C_DHEAD]) / (heads[j + 1][C_DHEAD] - heads[j][C_DHEAD])
                head = [
                    heads[j][k] + f * (heads[j + 1][k] - heads[j][k]) for k in range(len(heads[j]))
                ]
                break
        for ox, oy, grow in lanes:
            rx, ry = ox - bx, oy - by
            perp = abs(rx * uy - ry * ux)
            sstar = rx * ux + ry * uy
            if ok_slow and blocked(
                0,
                length,
                t_slow,
                lambda s, v=v_slow: _flat_time(s, v, a_s, a_r, ks),
                perp,
                sstar,
                rad,
                grow,
            ):
                ok_slow = False
            if (
                ok_fast
                and (not ok_slow or v_fast < v_slow)
                and blocked(
                    0,
                    length,
                    t_fast,
                    lambda s, v=v_fast: _flat_time(s, v, a_s, a_r, ks),
                    perp,
                    sstar,
                    rad,
                    grow,
                )
            ):
                ok_fast = False
            if chip is not None:

                def tc(s, ch=chip):
                    if s <= ch[C_D1]:
                        return s / ch[C_VXY]
                    if s <= ch[C_DROLL]:
                        return ch[C_T1] + (ch[C_TROLL] - ch[C_T1]) * (s - ch[C_D1]) / max(
                            ch[C_DROLL] - ch[C_D1], 1e-9
                        )
                    return ch[C_TROLL] + _flat_time(s - ch[C_DROLL], ch[C_VROLL], a_s, a_r, 1.0)

                if chip[C_SUP] == chip[C_SUP]:
                    up = min(chip[C_SUP], length)
                    blk = blocked(0, up, up / chip[C_VXY], tc, perp, sstar, rad, grow) or blocked(
                        chip[C_SDN], length, t_chip, tc, perp, sstar, rad, grow
                    )
                else:
                    blk = blocked(0, length, t_chip, tc, perp, sstar, rad, grow)
                if blk:
                    chip, t_chip = None, math.inf
            if head is not None:

                def th_(s, hv=head[C_VXY]):
                    return s / hv

                hv = head[C_VXY]
                if head[C_SUP] == head[C_SUP]:
                    up = min(head[C_SUP], length)
                    blk = blocked(0, up, up / hv, th_, perp, sstar, rad, grow) or blocked(
                        head[C_SDN], length, length / hv, th_, perp, sstar, rad, grow
                    )
                else:
                    blk = blocked(0, length, length / hv, th_, perp, sstar, rad, grow)
                if blk:
                    head = None

        def ab(tp, length=length, b=b):
            d = _reach(tp, p.receiver_react, p.receiver_acc, p.receiver_speed)
            return min(2 * math.atan(d / length), b)

        k = kc(c)
        if ok_fast:
            out[i, 0] = k * ab(t_fast) / (t_fast + t_shot)
        if ok_slow:
            out[i, 1] = ab(t_slow) / (t_slow + turn + t_shot)
        if chip is not None:
            out[i, 2] = k * ab(t_chip) / (t_chip + t_shot)
            out[i, 3] = ab(t_chip) / (t_chip + turn + t_shot)
        if head is not None:
            t_sh = _flat_time(shot, head[C_VXY], a_s, a_r, ks)
            if t_sh < math.inf:
                out[i, 4] = k * ab(head[C_THEAD]) / (head[C_THEAD] + t_sh)
    return out


def _aim_solve_us() -> float | None:
    try:
        from smallsize.skills.one_touch_aim import solve_heading
    except ImportError:
        return None
    rng = np.random.default_rng(0)
    cases = [(rng.normal(0, 2, 2), rng.normal(0, 1, 2), rng.uniform(2, 6)) for _ in range(200)]
    for v0, g, k in cases[:5]:
        solve_heading(v0, g, k)
    t = time.perf_counter()
    for v0, g, k in cases:
        solve_heading(v0, g, k)
    return (time.perf_counter() - t) / len(cases) * 1e6


def main(argv: list[str]) -> dict[str, Any]:
    ap = argparse.ArgumentParser(prog="bench evaluation")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--naive-every", type=int, default=10, help="naive loop on every K-th point")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    base_world = make_world(rng)
    planner = SupportPlanner()
    params = planner.params.field
    grid = field_grid(base_world.field, params.resolution)
    ws = Workspace()
    with _common.one_core() as cpu:
        planner.plan(base_world, SUPPORTERS)  # compile / load the kernels
        frame_ms, frame_cpu_ms, base_ms, base_cpu_ms = [], [], [], []
        for k in range(1, args.frames + 1):
            w = _jitter(base_world, rng, k)
            t0, c0 = time.perf_counter(), time.thread_time()
            planner.plan(w, SUPPORTERS)
            frame_ms.append((time.perf_counter() - t0) * 1e3)
            frame_cpu_ms.append((time.thread_time() - c0) * 1e3)
            if k % 4 == 0:
                t0, c0 = time.perf_counter(), time.thread_time()
                world_pass_field(w, SUPPORTERS, None, grid.points, params, None, ws)
                base_ms.append((time.perf_counter() - t0) * 1e3)
                base_cpu_ms.append((time.thread_time() - c0) * 1e3)
        # The naive loop on a subset, checked against the kernel on the same points.
        sub = grid.points[:: args.naive_every]
        skip = {5, *SUPPORTERS}
        mates = np.array([r.pos for r in base_world.ours if r.robot_id not in skip])
        opp = base_world.positions(False)
        ball = np.asarray(base_world.ball.pos)[:2]
        t0 = time.perf_counter()
        naive = naive_scores(sub, ball, base_world.field, opp, mates, params)
        naive_s = time.perf_counter() - t0
        ours = world_pass_field(base_world, SUPPORTERS, None, sub, params).score
        aim_us = _aim_solve_us()
    naive_full_ms = naive_s * 1e3 * len(grid.points) / len(sub)
    med = float(np.median(frame_ms))
    out: dict[str, Any] = {
        "pass_field_ms_div_a": round(med, 3),
        "pass_field_ms_div_a_p90": round(float(np.percentile(frame_ms, 90)), 3),
        "pass_field_ms_div_a_min": round(float(np.min(frame_ms)), 3),
        "pass_field_cpu_ms_div_a": round(float(np.median(frame_cpu_ms)), 3),
        "base_field_ms": round(float(np.median(base_ms)), 3),
        "base_field_cpu_ms": round(float(np.median(base_cpu_ms)), 3),
        "naive_ms_full_grid": round(naive_full_ms, 1),
        "naive_ratio": round(naive_full_ms / med, 1),
        "naive_points": len(sub),
        "naive_max_abs_diff": float(np.max(np.abs(naive - ours))),
        "aim_solve_us": None if aim_us is None else round(aim_us, 2),
        "grid_points": len(grid.points),
        "kinds": list(KINDS),
        "supporters": len(SUPPORTERS),
        "frames": args.frames,
        "cpu": cpu,
        "machine": platform.processor() or platform.machine(),
        "load_average_1min": round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None,
        "targets": TARGETS,
    }
    return out


if __name__ == "__main__":
    _common.run(main)
