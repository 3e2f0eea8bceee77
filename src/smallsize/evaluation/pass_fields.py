"""Pass evaluation fields of the seed paper (IV-B): where a pass followed by a shot is best.

Every point p of a grid (or any sampled points) is evaluated with the rest of the world held
fixed, by the paper's variables:

- d: the reachable area, the distance the receiver can travel (perpendicular to the pass) in
  the time the pass needs to reach p;
- a: the angle d subtends at the ball, a = 2 atan(d / |p - ball|) (the interval [-d, d] centred
  on p: the passer's margin of error);
- b: the widest unobstructed angle toward the goal from p, robots as circles (the shooting free
  angle; `goal_free_angles` below is a faster kernel of `free_angle.free_angle_widths`);
- c: the angle at p between the pass line (back toward the ball) and the shot toward the centre
  of the free angle: 0 = the shot goes back along the pass, 180 deg = straight on. This is the
  "pass-to-shot angle" of the paper's one-touch section (30-90 deg suits a one-touch) and the
  same angle as `skills.passing.pass_to_shot_angle`.

Pass times come from the declared ball models (`pass_time`): a flat pass is kicked at the speed
that arrives at the wanted receive speed (`one_touch_arrival` 2.2 m/s for a one-touch,
`receive_arrival` 1.5 m/s for a receiver that stops the ball), capped by the kick limit; a chip
at the fastest chip kick whose hops end before p (so it rolls when it reaches the receiver,
chip flight and bounces from the declared chip model); a header at the chip whose falling ball
passes over p at half the robot's height. Shots are flat kicks at `shot_speed`; a header's shot
leaves at the speed the ball came with. d is what the receiver covers from rest (reaction
delay, acceleration, top speed) in the pass time.

Hard constraints are multiplicative 0/1: inside the field, outside both defense areas, a pass
at least `min_pass_length` long, the ball reaching p at no less than `min_arrival_speed`, and a
clear lane: an opponent blocks where it can reach a point of the ball's path before the ball,
its circle grown by the distance it can run in the time the ball needs to get there (at least
the robot radius plus the ball's, at most `opp_reach_cap` more; checked where the opponent's
foot point on the path is, halfway on, and at the pass's end). Our robots that are not part of
the pass (not the passer, not the supporters being placed) are plain circles. A chipped ball
is blocked only where it is low (below robot height + ball radius + `clear_margin` it can be
intercepted): near the kick and after it falls again (its time over the hops taken linearly).
Shots see opponents and those robots of ours as circles. Whether the receiver can reach p in
time depends on the receiver and is applied per supporter (supporters.py).

Scores (rad/s, higher is better; `KINDS`):

- one_touch:       k(c) min(a, b) / (t_pass + t_shot)
- turn:            min(a, b) / (t_pass + t_receive + t_turn(c) + t_shot)  (receive-turn-shoot)
- chip_one_touch:  k(c) min(a, b) / (t_chip + t_shot)
- chip_turn:       min(a, b) / (t_chip + t_receive + t_turn(c) + t_shot)
- header:          k(c) min(a, b) / (t_head + t_shot at the header speed)  (pass speed = shot)

with k(c) = c / 45 deg up to 45 deg, 1 up to 90 deg, then falling linearly to 0 over `k_fall`.

Everything per point runs in one numba kernel (cache=True) over all points and kinds; nothing
in it depends on which of our robots will receive, so a frame computes it once for all
supporters.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, fields

import numba
import numpy as np

from smallsize.evaluation import pass_time as pt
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
    flat_pass_nb,
    flat_time_nb,
)
from smallsize.geom import FieldGeometry

__all__ = [
    "KINDS",
    "Grid",
    "PassField",
    "PassFieldParams",
    "field_grid",
    "goal_free_angles",
    "k_angle",
    "kind_indices",
    "pass_field",
    "world_pass_field",
]

KINDS = ("one_touch", "turn", "chip_one_touch", "chip_turn", "header")
ONE_TOUCH, TURN, CHIP_ONE_TOUCH, CHIP_TURN, HEADER = range(5)
N_KINDS = len(KINDS)

# The kind words of the tactics (position_for_pass ... kind) and what they cover.
KIND_ALIASES = {
    "any": KINDS,
    "all": KINDS,
    "flat": ("one_touch", "turn"),
    "chip": ("chip_one_touch", "chip_turn"),
    "deflection": ("one_touch", "header"),
}


def kind_indices(kinds: str | Iterable[str] | None) -> tuple[int, ...]:
    """Indices into KINDS for a kind name, an alias ("any", "flat", "chip", "deflection") or a
    list of them. None means every kind."""
    if kinds is None:
        return tuple(range(N_KINDS))
    words = [kinds] if isinstance(kinds, str) else list(kinds)
    out: list[int] = []
    for w in words:
        names = KIND_ALIASES.get(w, (w,))
        for name in names:
            if name not in KINDS:
                known = ", ".join((*KINDS, *KIND_ALIASES))
                raise ValueError(f"unknown pass kind {name!r}; known: {known}")
            i = KINDS.index(name)
            if i not in out:
                out.append(i)
    return tuple(sorted(out))


@dataclass(frozen=True)
class PassFieldParams:
    """Parameters of the pass fields. Units: m, s, m/s, m/s^2, rad, rad/s."""

    resolution: float = 0.1  # m, grid spacing of `field_grid` (issue 7: 10 cm)
    field_inset: float = 0.1  # m kept inside the field lines: a receiver needs room
    area_margin: float = 0.25  # m kept from both defense areas (rules + robot radius)
    min_pass_length: float = 0.5  # m: a shorter pass gains nothing
    max_kick_speed: float = 6.5  # m/s, flat kick limit (rules: ball <= 6.5 m/s)
    # Wanted receive speeds; keep equal to skills.passing.PassingParams (what the passer kicks).
    one_touch_arrival: float = 2.2  # m/s at a one-touch receiver (paper: passes of 2-4 m/s)
    receive_arrival: float = 1.5  # m/s at a receiver that stops the ball (dribbler holds it)
    min_arrival_speed: float = 0.3  # m/s: a ball slower than this at p stops short in practice
    shot_speed: float = 6.5  # m/s, kick speed of the shot (flat model for its time)
    robot_radius: float = 0.09  # m, robots as circles (rules' 0.18 m cylinder)
    ball_radius: float = 0.0215  # m
    robot_height: float = 0.15  # m (rules); a header meets the ball at half of it
    # The receiver's reach d: from rest after a reaction delay, accelerating to top speed.
    receiver_react: float = 0.1  # s
    receiver_acc: float = 3.0  # m/s^2 (strategy-level limit, ER-Force 3-3.5)
    receiver_speed: float = 2.0  # m/s
    # Opponents intercepting a pass: the same profile, grown circles capped at opp_reach_cap.
    opp_react: float = 0.3  # s before an opponent reacts to the kick (vision + decision)
    opp_acc: float = 3.0  # m/s^2
    opp_speed: float = 2.0  # m/s
    opp_reach_cap: float = 0.6  # m: farther, it would have to guess the pass before the kick
    # Receive-turn-shoot: stop the ball, then turn through c with the ball on the dribbler.
    receive_time: float = 0.2  # s to settle the ball
    turn_rate: float = 4.0  # rad/s while dribbling (a faster turn loses the ball)
    turn_acc: float = 20.0  # rad/s^2
    # k(c): 0 -> 1 up to 45 deg, 1 to 90 deg, then linearly to 0 over k_fall ("rapidly").
    k_full: float = math.radians(45.0)
    k_max: float = math.radians(90.0)
    k_fall: float = math.radians(20.0)  # skills.passing.one_touch_preference falls over 20 deg
    # Chips: one elevation, kick speeds up to the chip limit (RobotSpec.max_chip_speed).
    chip_angle_deg: float = 45.0
    chip_min_speed: float = 0.8  # m/s
    chip_max_speed: float = 3.0  # m/s (3D), ER-Force gen 2020
    chip_rows: int = 96  # kick speeds in the chip table
    clear_margin: float = 0.02  # m above robot height + ball radius to pass over a robot
    min_hop_height: float = 0.01  # m, hops lower than this end in rolling (ball_ground.py)


# Indices into the kernel's parameter vector.
(
    P_HL,
    P_HW,
    P_INSET,
    P_AREA_DEPTH,
    P_AREA_HW,
    P_AREA_MARGIN,
    P_MIN_LEN,
    P_KICK_MAX,
    P_VA_FAST,
    P_VA_SLOW,
    P_VMIN,
    P_SHOT_SPEED,
    P_ASL,
    P_ARO,
    P_KSW,
    P_R_REACT,
    P_R_ACC,
    P_R_VMAX,
    P_O_REACT,
    P_O_ACC,
    P_O_VMAX,
    P_O_CAP,
    P_RECV_T,
    P_TURN_W,
    P_TURN_A,
    P_K_FULL,
    P_K_MAX,
    P_K_FALL,
    N_PARAMS,
) = range(29)


@dataclass(frozen=True)
class Grid:
    """A regular grid of cell centres over the field: points[j * nx + i] = (xs[i], ys[j])."""

    xs: np.ndarray
    ys: np.ndarray
    points: np.ndarray  # (ny * nx, 2)

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.ys), len(self.xs))


@functools.lru_cache(maxsize=16)
def _grid(length: float, width: float, resolution: float) -> Grid:
    nx = max(1, int(round(length / resolution)))
    ny = max(1, int(round(width / resolution)))
    xs = -length / 2 + (np.arange(nx) + 0.5) * (length / nx)
    ys = -width / 2 + (np.arange(ny) + 0.5) * (width / ny)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.ascontiguousarray(np.column_stack([gx.ravel(), gy.ravel()]))
    for a in (xs, ys, pts):
        a.flags.writeable = False
    return Grid(xs, ys, pts)


def field_grid(field: FieldGeometry, resolution: float = 0.1) -> Grid:
    """Cell centres of a `resolution` grid over the playing area (cached per size)."""
    if not resolution > 0:
        raise ValueError("grid resolution must be > 0")
    return _grid(float(field.field_length), float(field.field_width), float(resolution))


def k_angle(c, params: PassFieldParams = PassFieldParams()):
    """The paper's angular preference k(c) (c in rad): linear 0 -> 1 to 45 deg, 1 to 90 deg,
    then falling linearly to 0 over `k_fall`."""
    c = np.asarray(c, float)
    rise = np.clip(c / params.k_full, 0.0, 1.0)
    fall = np.clip(1.0 - (c - params.k_max) / params.k_fall, 0.0, 1.0)
    out = np.where(c <= params.k_max, rise, fall)
    return float(out) if out.ndim == 0 else out


# ----- the kernel -------------------------------------------------------------------------------


@numba.njit(cache=True, inline="always")
def _reach(t, react, acc, vmax, t_acc):
    """Distance covered from rest in t after a reaction delay (accelerate, then cruise);
    t_acc = vmax / acc, worked out once by the caller."""
    te = t - react
    if te <= 0.0:
        return 0.0
    if acc <= 0.0:
        return vmax * te
    if te <= t_acc:
        return 0.5 * acc * te * te
    return vmax * te - 0.5 * vmax * t_acc


@numba.njit(cache=True, inline="always")
def _turn_time(theta, w, acc):
    """Rest-to-rest turn through theta with rate and acceleration limits."""
    if theta <= 0.0:
        return 0.0
    if theta <= w * w / acc:
        return 2.0 * math.sqrt(theta / acc)
    return theta / w + w / acc


@numba.njit(cache=True, inline="always")
def _k_of_c(c, full, cmax, fall):
    if c <= cmax:
        return min(c / full, 1.0)
    return max(0.0, 1.0 - (c - cmax) / fall)


MAX_OBSTACLES = 62  # per list: relevance is kept as bits of an int64 per point

# Index of the lowest set bit by a de Bruijn multiplication (no loop over the clear bits).
# fmt: off
_DEBRUIJN = np.array(
    [
        0, 1, 48, 2, 57, 49, 28, 3, 61, 58, 50, 42, 38, 29, 17, 4,
        62, 55, 59, 36, 53, 51, 43, 22, 45, 39, 33, 30, 24, 18, 12, 5,
        63, 47, 56, 27, 60, 41, 37, 16, 54, 35, 52, 21, 44, 32, 23, 11,
        46, 26, 40, 15, 34, 20, 31, 10, 25, 14, 19, 9, 13, 8, 7, 6,
    ],
    dtype=np.int64,
)
# fmt: on
_DEBRUIJN_MUL = np.int64(0x03F79D71B4CB0A89)


@numba.njit(cache=True, inline="always")
def _low_bit(bits):
    """(index of the lowest set bit, bits without it) of a non-zero int64."""
    low = bits & -bits
    return _DEBRUIJN[((low * _DEBRUIJN_MUL) >> 58) & 63], bits ^ low


# The shot masks only select the obstacles that `_free_gap` then tests again exactly (the same
# four conditions, in float64), so they may flag too many but never too few: they are worked
# out in float32 (twice the lanes per vector op) with the radii grown by this much, far more
# than float32 rounding can move a condition at field sizes (~1e-6 m at 10 m).
_MASK_SLACK = 1e-3  # m


@numba.njit(cache=True)
def _shot_masks(pts, ax, ay, ux, uy, vx, vy, y_a, y_b, fo, fr, mask):
    """mask[i]: bit j set where obstacle j may cut the cone from pts[i] to the segment.

    Branch-free and obstacle-major so the compiler vectorizes it over the points (float32: a
    superset of the exact selection, see _MASK_SLACK); the exact shadows are then computed
    only for the flagged obstacles.
    """
    n = pts.shape[0]
    au = ax * ux + ay * uy
    pu = np.empty(n, np.float32)
    pv = np.empty(n, np.float32)
    h = np.empty(n, np.float32)
    y0 = np.empty(n, np.float32)
    y1 = np.empty(n, np.float32)
    n0 = np.empty(n, np.float32)
    n1 = np.empty(n, np.float32)
    for i in range(n):
        u = pts[i, 0] * ux + pts[i, 1] * uy
        v = pts[i, 0] * vx + pts[i, 1] * vy
        hh = au - u
        e0 = y_a - v
        e1 = y_b - v
        pu[i] = u
        pv[i] = v
        h[i] = hh
        y0[i] = e0
        y1[i] = e1
        n0[i] = math.sqrt(hh * hh + e0 * e0)
        n1[i] = math.sqrt(hh * hh + e1 * e1)
        mask[i] = 0
    zero = np.float32(0.0)
    for j in range(fo.shape[0]):
        ou, ov = np.float32(fo[j, 0]), np.float32(fo[j, 1])
        r = np.float32(fr[j] + _MASK_SLACK)
        bit = np.int64(1) << np.int64(j)
        for i in range(n):
            ox = ou - pu[i]
            oy = ov - pv[i]
            rel = (
                (ox + r > zero)
                & (ox - r < h[i])
                & (h[i] * oy - y1[i] * ox <= r * n1[i])
                & (y0[i] * ox - h[i] * oy <= r * n0[i])
            )
            mask[i] |= np.int64(rel) * bit


@numba.njit(cache=True)
def _lane_masks(pts, bx, by, rel, rmax, mask):
    """mask[i]: bit j set where lane obstacle j (rel: position - ball) may come within rmax[j]
    of the segment from the ball to pts[i] (branch-free, vectorized over the points)."""
    n = pts.shape[0]
    dx = np.empty(n)
    dy = np.empty(n)
    ln = np.empty(n)
    for i in range(n):
        ex, ey = pts[i, 0] - bx, pts[i, 1] - by
        ln[i] = math.sqrt(ex * ex + ey * ey)
        inv = 1.0 / max(ln[i], 1e-12)
        dx[i] = ex * inv
        dy[i] = ey * inv
        mask[i] = 0
    for j in range(rel.shape[0]):
        ox, oy, rm = rel[j, 0], rel[j, 1], rmax[j]
        bit = np.int64(1) << np.int64(j)
        for i in range(n):
            perp = abs(ox * dy[i] - oy * dx[i])
            s = ox * dx[i] + oy * dy[i]
            hit = (perp < rm) & (s > -rm) & (s < ln[i] + rm)
            mask[i] |= np.int64(hit) * bit


@numba.njit(cache=True, inline="always")
def _free_gap(px, py, ax, ay, ux, uy, vx, vy, y_a, y_b, fo, fr, bits, s_lo, s_hi):
    """Widest free interval toward the target segment from (px, py), in the segment frame.

    The frame: u points from the field into the segment (perpendicular to it), v along it.
    fo holds the obstacles' (o.u, o.v); fr their radii; only those whose bit is set in `bits`
    are looked at (`_shot_masks`). Returns (width, y_lo, y_hi, h): the angular width, the
    interval's ends on the segment's line (v coordinate relative to the point) and the depth
    h of the point in front of the segment (width 0 when nothing is free or the point is
    behind it). s_lo/s_hi are scratch buffers at least as long as the obstacle list.
    """
    h = (ax - px) * ux + (ay - py) * uy
    if h <= 1e-9:
        return 0.0, 0.0, 0.0, h
    pv = px * vx + py * vy
    pu = px * ux + py * uy
    y0 = y_a - pv
    y1 = y_b - pv
    n0 = math.sqrt(h * h + y0 * y0)
    n1 = math.sqrt(h * h + y1 * y1)
    k = 0
    while bits != 0:
        j, bits = _low_bit(bits)
        ox = fo[j, 0] - pu
        oy = fo[j, 1] - pv
        r = fr[j]
        if ox + r <= 0.0 or ox - r >= h:
            continue  # wholly behind the point or beyond the segment's line
        if h * oy - y1 * ox > r * n1 or y0 * ox - h * oy > r * n0:
            continue  # outside the cone toward the segment
        d2 = ox * ox + oy * oy
        if d2 <= r * r:
            return 0.0, 0.0, 0.0, h  # standing inside an obstacle
        ca = math.sqrt(d2 - r * r)
        den = ca * ox - r * oy
        yu = h * (ca * oy + r * ox) / den if den > 0.0 else math.inf
        den = ca * ox + r * oy
        yl = h * (ca * oy - r * ox) / den if den > 0.0 else -math.inf
        if yu <= y0 or yl >= y1:
            continue
        # Insertion into the list sorted by start.
        m = k
        while m > 0 and s_lo[m - 1] > yl:
            s_lo[m] = s_lo[m - 1]
            s_hi[m] = s_hi[m - 1]
            m -= 1
        s_lo[m] = yl
        s_hi[m] = yu
        k += 1
    # Widest gap by angle: compare the cosines of the gaps' angles (no arctangent per gap).
    best_cos = 2.0
    best0 = y0
    best1 = y0
    cursor = y0
    for m in range(k):
        if s_lo[m] > cursor:
            g1 = min(s_lo[m], y1)
            cw = (h * h + cursor * g1) / math.sqrt((h * h + cursor * cursor) * (h * h + g1 * g1))
            if cw < best_cos:
                best_cos, best0, best1 = cw, cursor, g1
        cursor = max(cursor, s_hi[m])
        if cursor >= y1:
            break
    if y1 > cursor:
        cw = (h * h + cursor * y1) / math.sqrt((h * h + cursor * cursor) * (h * h + y1 * y1))
        if cw < best_cos:
            best_cos, best0, best1 = cw, cursor, y1
    if best_cos >= 1.0 or best1 <= best0:
        return 0.0, 0.0, 0.0, h
    return math.acos(max(-1.0, best_cos)), best0, best1, h


@numba.njit(cache=True)
def _free_many(pts, ax, ay, ux, uy, vx, vy, y_a, y_b, fo, fr):
    n = pts.shape[0]
    out = np.empty((n, 3))
    s_lo = np.empty(fo.shape[0] + 1)
    s_hi = np.empty(fo.shape[0] + 1)
    mask = np.empty(n, np.int64)
    _shot_masks(pts, ax, ay, ux, uy, vx, vy, y_a, y_b, fo, fr, mask)
    for i in range(n):
        w, g0, g1, h = _free_gap(
            pts[i, 0], pts[i, 1], ax, ay, ux, uy, vx, vy, y_a, y_b, fo, fr, mask[i], s_lo, s_hi
        )
        out[i, 0] = w
        out[i, 1] = math.atan2(g0, h) if w > 0.0 else 0.0
        out[i, 2] = math.atan2(g1, h) if w > 0.0 else 0.0
    return out


# Ball motion along the pass, for the lane check: path = (mode, ...) with the constants of its
# time at a distance worked out once per point (`_flat_path`, `_chip_path`, `_head_path`).
_FLAT, _CHIP, _HEAD = 0.0, 1.0, 2.0
# How `flat_time_nb` goes for a kick: never arrives, constant speed, slide then roll, roll only.
_NEVER, _CONST, _SLIDE_ROLL, _ROLL_ONLY = 0.0, 1.0, 2.0, 3.0


@numba.njit(cache=True, inline="always")
def _flat_consts(v0, a_s, ks):
    """(phases, v1, s1, t1) of a flat kick at v0: what `flat_time_nb` works out before it
    looks at the distance, by the same operations (so `_flat_time_at` is bit-identical)."""
    if v0 <= 0.0:
        return _NEVER, 0.0, 0.0, 0.0
    if ks >= 1.0:
        return _ROLL_ONLY, v0, 0.0, 0.0
    v1 = ks * v0
    if a_s <= 0.0:
        return _CONST, v1, 0.0, 0.0
    s1 = (v0 * v0 - v1 * v1) / (2.0 * a_s)
    return _SLIDE_ROLL, v1, s1, (v0 - v1) / a_s


@numba.njit(cache=True, inline="always")
def _flat_time_at(s, v0, phases, v1, s1, t1, a_s, a_r):
    """flat_time_nb(s, v0, ...) from the kick's `_flat_consts`."""
    if s <= 0.0:
        return 0.0
    if phases == _NEVER:
        return math.inf
    if phases == _CONST:
        return s / v0
    if phases == _SLIDE_ROLL and s <= s1:
        return (v0 - math.sqrt(max(v0 * v0 - 2.0 * a_s * s, 0.0))) / a_s
    ds = s - s1
    if a_r <= 0.0:
        return t1 + ds / v1 if v1 > 0.0 else math.inf
    disc = v1 * v1 - 2.0 * a_r * ds
    if disc < 0.0:
        return math.inf
    return t1 + (v1 - math.sqrt(disc)) / a_r


@numba.njit(cache=True, inline="always")
def _flat_path(v0, a_s, ks):
    """A flat kick at v0."""
    phases, v1, s1, t1 = _flat_consts(v0, a_s, ks)
    return (_FLAT, v0, phases, v1, s1, t1, 0.0, 0.0, 0.0, 0.0)


@numba.njit(cache=True, inline="always")
def _chip_path(vxy, d1, t1, dr, tr, vr, a_s):
    """A chip with ground speed vxy landing first at d1 (time t1), hopping until dr (time tr)
    and rolling from there at vr."""
    phases = _flat_consts(vr, a_s, 1.0)[0]
    return (_CHIP, vxy, d1, t1, dr, tr, max(dr - d1, 1e-9), tr - t1, vr, phases)


@numba.njit(cache=True, inline="always")
def _head_path(vxy):
    """A header's chip flying at vxy over the whole pass."""
    return (_HEAD, vxy, math.inf, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@numba.njit(cache=True, inline="always")
def _time_at(path, s, a_s, a_r):
    """Ball time at distance s along a pass (the hops taken linearly in time)."""
    mode, a, b, c, d, e, f, g, h, k = path
    if mode == _FLAT:  # (v0, phases, v1, s1, t1)
        return _flat_time_at(s, a, b, c, d, e, a_s, a_r)
    if s <= b or mode == _HEAD:  # (vxy, d1, t1, dr, tr, dr - d1, tr - t1, vr, phases)
        return s / a
    if s <= d:  # the hops: linear between first touchdown and the end of the hops
        return c + g * (s - b) / f
    return e + _flat_time_at(s - d, h, k, h, 0.0, 0.0, a_s, a_r)


@numba.njit(cache=True, inline="always")
def _growth(t, opp):
    """How far an opponent grows by time t after the kick: min(reach(t), cap).
    opp = (react, acc, vmax, t_acc, cap)."""
    return min(_reach(t, opp[0], opp[1], opp[2], opp[3]), opp[4])


@numba.njit(cache=True, inline="always")
def _range_blocked(perp, sstar, rad, grow, lo, hi, g_hi, path, opp, a_s, a_r):
    """Whether an obstacle reaches the ball's path on [lo, hi] (distance along the pass) before
    the ball: its circle (rad) grown by what it can run by then when grow > 0.

    g_hi is the growth at the ball's time at hi (`_growth`, worked out once per point), the
    most it gets, so it bounds where along the path the obstacle can matter at all: within
    w = sqrt((rad + g_hi)^2 - perp^2) of its foot point. On that window the distance grows
    away from the foot point and the growth with s, so the check is at the window's point
    nearest the foot, halfway to its end, and its end when that is the range's end (an inner
    end is exactly too far by construction).
    """
    if hi < lo:
        return False
    if grow <= 0.0:
        sa = min(max(sstar, lo), hi)
        dd = sa - sstar
        return perp * perp + dd * dd < rad * rad
    reach = rad + g_hi
    w2 = reach * reach - perp * perp
    if w2 <= 0.0:
        return False
    w = math.sqrt(w2)
    # Past the window's inner end the obstacle is farther than it can grow: only the range's
    # own end is worth a look (there the growth is the most it gets).
    end_counts = sstar + w >= hi
    lo = max(lo, sstar - w)
    hi = min(hi, sstar + w)
    if hi < lo:
        return False
    sa = max(sstar, lo) if sstar <= hi else hi
    n = 1 if hi - sa < 1e-6 else (3 if end_counts else 2)
    s = sa
    for k in range(n):
        dd = s - sstar
        d2 = perp * perp + dd * dd
        if d2 < rad * rad:
            return True
        g = rad + _growth(_time_at(path, s, a_s, a_r), opp)
        if d2 < g * g:
            return True
        s = 0.5 * (sa + hi) if k == 0 else hi
    return False


_LOOKUP_STEP = 0.01  # m, spacing of the distance -> table row lookups


def _lookup_index(col: np.ndarray) -> np.ndarray:
    """index[q] = the largest row j with col[j] <= q * _LOOKUP_STEP (-1 when none)."""
    top = float(col[-1]) if len(col) else 0.0
    qs = np.arange(int(top / _LOOKUP_STEP) + 2) * _LOOKUP_STEP
    return np.searchsorted(col, qs, side="right").astype(np.int64) - 1


@numba.njit(cache=True, inline="always")
def _lookup_le(col, index, x):
    """Largest index j with col[j] <= x (col increasing); -1 when none. O(1): a coarse index
    by distance, then the few rows between its step and x."""
    if x < 0.0:
        return -1
    q = min(int(x / _LOOKUP_STEP), index.shape[0] - 1)
    j = index[q]
    while j + 1 < col.shape[0] and col[j + 1] <= x:
        j += 1
    return j


@numba.njit(cache=True, inline="always")
def _empty_row(i, t_pass, t_total, d_out, lane_ok, score):
    """Kinds of point i that cannot be played: no time, no reach, no lane, no score."""
    for q in range(N_KINDS):
        t_pass[i, q] = math.inf
        t_total[i, q] = math.inf
        d_out[i, q] = 0.0
        lane_ok[i, q] = 0
        score[i, q] = 0.0


@numba.njit(cache=True, inline="always")
def _min_ab(dq, length, b, tb):
    """min(a, b) with a = 2 atan(dq / length) and tb = tan(b / 2): an arctangent only where
    a < b."""
    return b if dq >= tb * length else 2.0 * math.atan(dq / length)


@numba.njit(cache=True)
def _kernel(
    pts,
    bx,
    by,
    seg,
    fo,
    fr,
    lane_rel,
    lane_rad,
    lane_grow,
    prm,
    chip,
    droll,
    droll_idx,
    head,
    dhead,
    dhead_idx,
    hard,
    b_out,
    c_out,
    aim_out,
    shot_len,
    pass_len,
    t_pass,
    t_total,
    d_out,
    lane_ok,
    score,
):
    """Every output row is written once: the kinds that fail a hard constraint (of the point,
    the free angle, the shot, the lane) at their empty values (`_empty_row`), the rest at
    theirs. The parameters are read into locals once (the outputs could alias `prm` for all
    the compiler knows, so reads in the loop would be repeated after every store)."""
    ax, ay, ux, uy = seg[0], seg[1], seg[2], seg[3]
    vx, vy, y_a, y_b = seg[4], seg[5], seg[6], seg[7]
    hl, hw, inset = prm[P_HL], prm[P_HW], prm[P_INSET]
    ad, ahw, am = prm[P_AREA_DEPTH], prm[P_AREA_HW], prm[P_AREA_MARGIN]
    a_s, a_r, ks = prm[P_ASL], prm[P_ARO], prm[P_KSW]
    min_len, vmax, vmin = prm[P_MIN_LEN], prm[P_KICK_MAX], prm[P_VMIN]
    va_fast, va_slow, shot_speed = prm[P_VA_FAST], prm[P_VA_SLOW], prm[P_SHOT_SPEED]
    k_full, k_max, k_fall = prm[P_K_FULL], prm[P_K_MAX], prm[P_K_FALL]
    recv_t, turn_w, turn_a = prm[P_RECV_T], prm[P_TURN_W], prm[P_TURN_A]
    r_react, r_acc, r_vmax = prm[P_R_REACT], prm[P_R_ACC], prm[P_R_VMAX]
    r_tacc = r_vmax / r_acc if r_acc > 0.0 else 0.0
    o_acc, o_vmax = prm[P_O_ACC], prm[P_O_VMAX]
    opp = (prm[P_O_REACT], o_acc, o_vmax, o_vmax / o_acc if o_acc > 0.0 else 0.0, prm[P_O_CAP])
    s_lo = np.empty(fo.shape[0] + 1)
    s_hi = np.empty(fo.shape[0] + 1)
    shot_mask = np.empty(pts.shape[0], np.int64)
    _shot_masks(pts, ax, ay, ux, uy, vx, vy, y_a, y_b, fo, fr, shot_mask)
    rmax_all = np.empty(lane_rel.shape[0])
    for q in range(lane_rel.shape[0]):
        rmax_all[q] = lane_rad[q] + (opp[4] if lane_grow[q] > 0.0 else 0.0)
    lane_mask = np.empty(pts.shape[0], np.int64)
    _lane_masks(pts, bx, by, lane_rel, rmax_all, lane_mask)
    n_head = head.shape[0]
    for i in range(pts.shape[0]):
        px, py = pts[i, 0], pts[i, 1]
        dx, dy = px - bx, py - by
        length = math.sqrt(dx * dx + dy * dy)
        pass_len[i] = length
        # Hard constraints of the point itself.
        ok = abs(px) <= hl - inset and abs(py) <= hw - inset and length >= min_len
        if ok and abs(py) < ahw + am and abs(px) > hl - ad - am:
            ok = False  # inside a defense area (grown by the margin)
        hard[i] = 1 if ok else 0
        b = 0.0
        if ok:
            # b: the free angle, and the shot along its centre.
            b, g0, g1, h = _free_gap(
                px, py, ax, ay, ux, uy, vx, vy, y_a, y_b, fo, fr, shot_mask[i], s_lo, s_hi
            )
        b_out[i] = b
        if b <= 0.0:
            c_out[i] = 0.0
            aim_out[i, 0] = px
            aim_out[i, 1] = py
            shot_len[i] = 0.0
            _empty_row(i, t_pass, t_total, d_out, lane_ok, score)
            continue
        # The shot along the interval's bisector (sum of the unit rays to its two ends).
        n0 = 1.0 / math.sqrt(h * h + g0 * g0)
        n1 = 1.0 / math.sqrt(h * h + g1 * g1)
        cf, sf = h * (n0 + n1), g0 * n0 + g1 * n1
        nb = math.sqrt(cf * cf + sf * sf)
        cf /= nb
        sf /= nb
        sdx, sdy = cf * ux + sf * vx, cf * uy + sf * vy
        lshot = h / cf
        shot_len[i] = lshot
        aim_out[i, 0] = px + lshot * sdx
        aim_out[i, 1] = py + lshot * sdy
        dx /= length
        dy /= length
        cc = -(dx * sdx + dy * sdy)  # (ball - p) is -pass direction
        c = math.acos(min(1.0, max(-1.0, cc)))
        c_out[i] = c
        t_shot = flat_time_nb(lshot, shot_speed, a_s, a_r, ks)
        if not t_shot < math.inf:
            _empty_row(i, t_pass, t_total, d_out, lane_ok, score)
            continue
        kc = _k_of_c(c, k_full, k_max, k_fall)
        t_turn = recv_t + _turn_time(c, turn_w, turn_a)

        # Flat passes: kicked for the wanted arrival speed, capped by the kick limit.
        v_fast, t_fast, va_fast_end = flat_pass_nb(length, va_fast, vmax, a_s, a_r, ks)
        v_slow, t_slow, va_slow_end = flat_pass_nb(length, va_slow, vmax, a_s, a_r, ks)
        # A capped kick may arrive too slowly (or not at all).
        fast_ok = t_fast < math.inf and va_fast_end >= vmin
        slow_ok = t_slow < math.inf and va_slow_end >= vmin
        # Chip: the fastest kick whose hops end before p; it must still roll at p.
        j = _lookup_le(droll, droll_idx, length)
        chip_ok = j >= 0
        t_chip = math.inf
        c_vxy = c_d1 = c_t1 = c_dr = c_tr = c_vr = 1.0
        c_up = c_dn = 0.0
        if chip_ok:
            c_vxy, c_d1, c_t1 = chip[j, C_VXY], chip[j, C_D1], chip[j, C_T1]
            c_dr, c_tr, c_vr = chip[j, C_DROLL], chip[j, C_TROLL], chip[j, C_VROLL]
            c_up, c_dn = chip[j, C_SUP], chip[j, C_SDN]
            ds = length - c_dr
            vend2 = c_vr * c_vr - 2.0 * a_r * ds
            if chip[j, C_DSTOP] <= length or vend2 < vmin * vmin:
                chip_ok = False
            else:
                t_chip = c_tr + flat_time_nb(ds, c_vr, a_s, a_r, 1.0)
        # Header: the chip whose falling ball passes p at half the robot's height.
        jh = _lookup_le(dhead, dhead_idx, length)
        head_ok = 0 <= jh < n_head - 1
        t_head = math.inf
        h_vxy = 1.0
        h_up = h_dn = 0.0
        if head_ok:
            w = (length - dhead[jh]) / max(dhead[jh + 1] - dhead[jh], 1e-12)
            h_vxy = head[jh, 0] + w * (head[jh + 1, 0] - head[jh, 0])
            t_head = head[jh, 1] + w * (head[jh + 1, 1] - head[jh, 1])
            h_up = head[jh, 2] + w * (head[jh + 1, 2] - head[jh, 2])
            h_dn = head[jh, 3] + w * (head[jh + 1, 3] - head[jh, 3])
        # Lanes: project every obstacle once, check the kinds it could block. The paths' time
        # constants and the growth at each range's end are the point's, not the obstacle's.
        bits = lane_mask[i]
        fast = slow = _flat_path(1.0, a_s, ks)
        g_fast = g_slow = g_chip_up = g_chip = g_head_up = g_head = 0.0
        chip_path = head_path = _head_path(1.0)
        c_upto = h_upto = 0.0
        chip_rises = c_up == c_up  # the chip rises above the robots on [c_up, c_dn]
        head_rises = h_up == h_up
        if bits != 0:  # only what the kinds still open need
            if fast_ok:
                fast = _flat_path(v_fast, a_s, ks)
                g_fast = _growth(t_fast, opp)
            if slow_ok:
                slow = _flat_path(v_slow, a_s, ks)
                g_slow = _growth(t_slow, opp)
            if chip_ok:
                chip_path = _chip_path(c_vxy, c_d1, c_t1, c_dr, c_tr, c_vr, a_s)
                c_upto = min(c_up, length)
                if chip_rises:
                    g_chip_up = _growth(c_upto / c_vxy, opp)
                g_chip = _growth(t_chip, opp)
            if head_ok:
                head_path = _head_path(h_vxy)
                h_upto = min(h_up, length)
                if head_rises:
                    g_head_up = _growth(h_upto / h_vxy, opp)
                g_head = _growth(length / h_vxy, opp)
        while bits != 0:
            q, bits = _low_bit(bits)
            if not (fast_ok or slow_ok or chip_ok or head_ok):
                break
            ox, oy = lane_rel[q, 0], lane_rel[q, 1]
            rad, grow = lane_rad[q], lane_grow[q]
            perp = abs(ox * dy - oy * dx)
            sstar = ox * dx + oy * dy
            if slow_ok and _range_blocked(
                perp, sstar, rad, grow, 0.0, length, g_slow, slow, opp, a_s, a_r
            ):
                slow_ok = False
            # A faster ball is everywhere earlier: what does not block the slow pass does not
            # block the fast one.
            if (
                fast_ok
                and (not slow_ok or v_fast < v_slow)
                and _range_blocked(perp, sstar, rad, grow, 0.0, length, g_fast, fast, opp, a_s, a_r)
            ):
                fast_ok = False
            if chip_ok:
                if chip_rises:
                    blk = _range_blocked(
                        perp, sstar, rad, grow, 0.0, c_upto, g_chip_up, chip_path, opp, a_s, a_r
                    ) or _range_blocked(
                        perp, sstar, rad, grow, c_dn, length, g_chip, chip_path, opp, a_s, a_r
                    )
                else:
                    blk = _range_blocked(
                        perp, sstar, rad, grow, 0.0, length, g_chip, chip_path, opp, a_s, a_r
                    )
                if blk:
                    chip_ok = False
            if head_ok:
                if head_rises:
                    blk = _range_blocked(
                        perp, sstar, rad, grow, 0.0, h_upto, g_head_up, head_path, opp, a_s, a_r
                    ) or _range_blocked(
                        perp, sstar, rad, grow, h_dn, length, g_head, head_path, opp, a_s, a_r
                    )
                else:
                    blk = _range_blocked(
                        perp, sstar, rad, grow, 0.0, length, g_head, head_path, opp, a_s, a_r
                    )
                if blk:
                    head_ok = False
        # Scores: the receiver's reach d for every kind that arrives, min(a, b) only for the
        # kinds that score (lane clear, and k(c) > 0 where it counts: 0 * x is 0).
        t_pass[i, ONE_TOUCH] = t_fast
        t_pass[i, TURN] = t_slow
        t_pass[i, CHIP_ONE_TOUCH] = t_chip
        t_pass[i, CHIP_TURN] = t_chip
        t_pass[i, HEADER] = t_head
        d_fast = _reach(t_fast, r_react, r_acc, r_vmax, r_tacc) if t_fast < math.inf else 0.0
        d_slow = _reach(t_slow, r_react, r_acc, r_vmax, r_tacc) if t_slow < math.inf else 0.0
        d_chip = _reach(t_chip, r_react, r_acc, r_vmax, r_tacc) if t_chip < math.inf else 0.0
        d_head = _reach(t_head, r_react, r_acc, r_vmax, r_tacc) if t_head < math.inf else 0.0
        d_out[i, ONE_TOUCH] = d_fast
        d_out[i, TURN] = d_slow
        d_out[i, CHIP_ONE_TOUCH] = d_chip
        d_out[i, CHIP_TURN] = d_chip
        d_out[i, HEADER] = d_head
        lane_ok[i, ONE_TOUCH] = 1 if fast_ok else 0
        lane_ok[i, TURN] = 1 if slow_ok else 0
        lane_ok[i, CHIP_ONE_TOUCH] = 1 if chip_ok else 0
        lane_ok[i, CHIP_TURN] = 1 if chip_ok else 0
        lane_ok[i, HEADER] = 1 if head_ok else 0
        for q in range(N_KINDS):
            t_total[i, q] = math.inf
            score[i, q] = 0.0
        tb = math.tan(0.5 * b) if fast_ok or slow_ok or chip_ok or head_ok else 0.0
        if fast_ok:
            t_total[i, ONE_TOUCH] = t_fast + t_shot
            if kc > 0.0:
                ab = _min_ab(d_fast, length, b, tb)
                score[i, ONE_TOUCH] = kc * ab / t_total[i, ONE_TOUCH]
        if slow_ok:
            t_total[i, TURN] = t_slow + t_turn + t_shot
            score[i, TURN] = _min_ab(d_slow, length, b, tb) / t_total[i, TURN]
        if chip_ok:
            ab = _min_ab(d_chip, length, b, tb)
            t_total[i, CHIP_ONE_TOUCH] = t_chip + t_shot
            score[i, CHIP_ONE_TOUCH] = kc * ab / (t_chip + t_shot)
            t_total[i, CHIP_TURN] = t_chip + t_turn + t_shot
            score[i, CHIP_TURN] = ab / t_total[i, CHIP_TURN]
        if head_ok:
            t_sh = flat_time_nb(lshot, h_vxy, a_s, a_r, ks)  # pass speed = shot speed
            if t_sh < math.inf:
                t_total[i, HEADER] = t_head + t_sh
                if kc > 0.0:
                    ab = _min_ab(d_head, length, b, tb)
                    score[i, HEADER] = kc * ab / t_total[i, HEADER]


# ----- Python side ------------------------------------------------------------------------------


@dataclass
class PassField:
    """The evaluation at every point: per point (n,) and per point and kind (n, len(KINDS)).

    Points failing a point-wide hard constraint (`hard` false) or without a free angle have
    score 0 and infinite times. `score[:, k]` is already the product of every hard constraint
    except the receiver's reach (applied per supporter).
    """

    points: np.ndarray  # (n, 2)
    ball: np.ndarray  # (2,) where the pass starts
    hard: np.ndarray  # (n,) bool: in the field, out of the defense areas, long enough
    b: np.ndarray  # (n,) rad, free angle on the target
    c: np.ndarray  # (n,) rad, pass-to-shot angle
    aim: np.ndarray  # (n, 2) shot target: the centre of the free angle on the goal line
    shot_len: np.ndarray  # (n,) m
    pass_len: np.ndarray  # (n,) m
    t_pass: np.ndarray  # (n, K) s, ball from the kick to p
    t_total: np.ndarray  # (n, K) s, pass + (receive, turn) + shot
    d: np.ndarray  # (n, K) m, reachable distance of the receiver in the pass time
    lane_ok: np.ndarray  # (n, K) bool: the ball gets to p (clear lane, arrives)
    score: np.ndarray  # (n, K)
    grid_shape: tuple[int, int] | None = None  # (ny, nx) when points is a field_grid
    params: PassFieldParams | None = None

    kinds = KINDS

    @property
    def a(self) -> np.ndarray:
        """(n, K) rad, the angle the reachable interval [-d, d] subtends at the ball."""
        return 2.0 * np.arctan2(self.d, self.pass_len[:, None])

    def column(self, kind: str) -> int:
        return KINDS.index(kind)

    def score_of(self, kind: str | Iterable[str] | None = None) -> np.ndarray:
        """(n,) score of one kind, or the best over several (alias words allowed)."""
        idx = kind_indices(kind)
        return self.score[:, list(idx)].max(axis=1)

    def as_grid(self, values: np.ndarray) -> np.ndarray:
        if self.grid_shape is None:
            raise ValueError("this field was not evaluated on a field grid")
        return np.asarray(values).reshape(self.grid_shape)


class Workspace:
    """Output arrays kept between calls (one per caller that evaluates every frame)."""

    def __init__(self) -> None:
        self._n = -1
        self._arrays: tuple[np.ndarray, ...] = ()

    def arrays(self, n: int) -> tuple[np.ndarray, ...]:
        if n != self._n:
            k = N_KINDS
            self._arrays = (
                np.empty(n, np.uint8),  # hard
                np.empty(n),  # b
                np.empty(n),  # c
                np.empty((n, 2)),  # aim
                np.empty(n),  # shot_len
                np.empty(n),  # pass_len
                np.empty((n, k)),  # t_pass
                np.empty((n, k)),  # t_total
                np.empty((n, k)),  # d
                np.empty((n, k), np.uint8),  # lane_ok
                np.empty((n, k)),  # score
            )
            self._n = n
        return self._arrays


@functools.lru_cache(maxsize=16)
def _param_vector(field: FieldGeometry, p: PassFieldParams) -> np.ndarray:
    bm = field.ball_model
    prm = np.zeros(N_PARAMS)
    prm[P_HL], prm[P_HW], prm[P_INSET] = field.half_length, field.half_width, p.field_inset
    prm[P_AREA_DEPTH] = field.penalty_area_depth
    prm[P_AREA_HW] = field.penalty_area_width / 2.0
    prm[P_AREA_MARGIN] = p.area_margin
    prm[P_MIN_LEN], prm[P_KICK_MAX] = p.min_pass_length, p.max_kick_speed
    prm[P_VA_FAST], prm[P_VA_SLOW] = p.one_touch_arrival, p.receive_arrival
    prm[P_VMIN], prm[P_SHOT_SPEED] = p.min_arrival_speed, p.shot_speed
    prm[P_ASL], prm[P_ARO], prm[P_KSW] = abs(bm.acc_slide), abs(bm.acc_roll), bm.k_switch
    prm[P_R_REACT], prm[P_R_ACC], prm[P_R_VMAX] = (
        p.receiver_react,
        p.receiver_acc,
        p.receiver_speed,
    )
    prm[P_O_REACT], prm[P_O_ACC], prm[P_O_VMAX] = p.opp_react, p.opp_acc, p.opp_speed
    prm[P_O_CAP] = p.opp_reach_cap
    prm[P_RECV_T], prm[P_TURN_W], prm[P_TURN_A] = p.receive_time, p.turn_rate, p.turn_acc
    prm[P_K_FULL], prm[P_K_MAX], prm[P_K_FALL] = p.k_full, p.k_max, p.k_fall
    return prm  # cached: not to be changed by callers


@functools.lru_cache(maxsize=32)
def _chip_tables(field_models, p: PassFieldParams):
    bm, cm = field_models
    table = pt.chip_table(
        bm,
        cm,
        angle_deg=p.chip_angle_deg,
        min_speed=p.chip_min_speed,
        max_speed=p.chip_max_speed,
        n=p.chip_rows,
        clear_height=p.robot_height + p.ball_radius + p.clear_margin,
        header_height=p.robot_height / 2.0,
        ball_radius=p.ball_radius,
        min_hop_height=p.min_hop_height,
    )
    rows = table.rows
    chip = np.ascontiguousarray(rows)
    droll = np.ascontiguousarray(rows[:, C_DROLL])
    valid = np.isfinite(rows[:, C_DHEAD])
    hrows = rows[valid]
    head = np.ascontiguousarray(
        np.column_stack([hrows[:, C_VXY], hrows[:, C_THEAD], hrows[:, C_SUP], hrows[:, C_SDN]])
    )
    dhead = np.ascontiguousarray(hrows[:, C_DHEAD])
    droll_idx, dhead_idx = _lookup_index(droll), _lookup_index(dhead)
    # Cached and shared: not to be changed (left writable so numba compiles one kernel).
    return table, chip, droll, droll_idx, head, dhead, dhead_idx


# The per-frame constants by the identity of (field, params): the lru caches above hash the
# dataclasses field by field, which costs more than the lookup saves at every frame.
_CONSTANTS: dict[tuple[int, int], tuple] = {}


def _field_constants(field: FieldGeometry, p: PassFieldParams) -> tuple:
    """(_param_vector, _chip_tables) of this field and these parameters."""
    hit = _CONSTANTS.get((id(field), id(p)))
    if hit is not None and hit[0] is field and hit[1] is p:
        return hit[2], hit[3]
    prm = _param_vector(field, p)
    tables = _chip_tables((field.ball_model, field.chip_model), p)
    if len(_CONSTANTS) >= 16:
        _CONSTANTS.clear()
    _CONSTANTS[(id(field), id(p))] = (field, p, prm, tables)
    return prm, tables


_GOAL_FRAMES: dict[int, tuple] = {}


def _goal_frame(field: FieldGeometry) -> np.ndarray:
    """_segment_frame of their goal mouth, facing the field (cached: not to be changed)."""
    hit = _GOAL_FRAMES.get(id(field))
    if hit is not None and hit[0] is field:
        return hit[1]
    a, b = field.goal_posts(False)
    seg = _segment_frame(a, b, (-1.0, 0.0))
    if len(_GOAL_FRAMES) >= 16:
        _GOAL_FRAMES.clear()
    _GOAL_FRAMES[id(field)] = (field, seg)
    return seg


def _segment_frame(seg_a, seg_b, facing) -> np.ndarray:
    a, b = np.asarray(seg_a, float), np.asarray(seg_b, float)
    e = b - a
    n = float(np.hypot(*e))
    if n < 1e-9:
        raise ValueError("the target segment has no length")
    normal = np.array([-e[1], e[0]]) / n
    f = np.asarray(facing, float)
    if float(np.hypot(*f)) < 1e-12:
        raise ValueError("the target segment needs the side it is open to (facing)")
    if normal @ f < 0:
        normal = -normal
    u = -normal  # from the open side into the segment
    v = np.array([-u[1], u[0]])
    return np.array([a[0], a[1], u[0], u[1], v[0], v[1], a @ v, b @ v])


def _obstacles(*groups) -> tuple[np.ndarray, ...]:
    arrays = [np.asarray(g, float).reshape(-1, 2) for g in groups]
    return tuple(np.ascontiguousarray(a) for a in arrays)


def goal_free_angles(
    points, seg_a, seg_b, obstacles, radius=0.09, facing=(-1.0, 0.0)
) -> np.ndarray:
    """(n, 2) [lo, hi] absolute angles of the widest free interval toward the segment (lo ==
    hi when none), like `free_angle.free_angle_widths` but without its per-point allocations
    and trigonometry per obstacle (cone culling, tangent shadows on the segment's line). The
    segment must face `facing` (its normal side); the pass fields use this kernel."""
    seg = _segment_frame(seg_a, seg_b, facing)
    (obs,) = _obstacles(obstacles)
    if len(obs) > MAX_OBSTACLES:
        raise ValueError(f"at most {MAX_OBSTACLES} obstacles, got {len(obs)}")
    rad = np.ascontiguousarray(np.broadcast_to(np.asarray(radius, float), (len(obs),)), float)
    u, v = seg[2:4], seg[4:6]
    fo = np.ascontiguousarray(np.column_stack([obs @ u, obs @ v]))
    pts = np.array(points, float).reshape(-1, 2)
    raw = _free_many(pts, *seg, fo, rad)
    base = math.atan2(u[1], u[0])
    out = np.empty((len(pts), 2))
    out[:, 0] = base + raw[:, 1]
    out[:, 1] = base + raw[:, 2]
    none = raw[:, 0] <= 0.0
    if np.any(none):  # as free_angle: an empty interval at the direction of the midpoint
        mid = 0.5 * (np.asarray(seg_a, float) + np.asarray(seg_b, float)) - pts[none]
        out[none, 0] = out[none, 1] = np.arctan2(mid[:, 1], mid[:, 0])
    return out


def pass_field(
    points,
    ball,
    field: FieldGeometry,
    opponents=(),
    teammates=(),
    params: PassFieldParams | None = None,
    target: tuple | None = None,
    grid_shape: tuple[int, int] | None = None,
    workspace: Workspace | None = None,
) -> PassField:
    """Evaluate every pass kind at `points` (n, 2) for a pass from `ball` (2,).

    opponents: (k, 2) their robots (block shots; grown circles on the lane). teammates: (m, 2)
    our robots that stay where they are (block shots and lanes as plain circles): leave out the
    passer and the supporters being placed. target: (seg_a, seg_b, facing) of what the shot
    aims at; default their goal mouth. workspace: reuse its output arrays (the returned field
    is then only valid until the next call with the same workspace; saves the page faults of
    fresh arrays every frame).
    """
    p = params or PassFieldParams()
    pts = np.ascontiguousarray(np.asarray(points, float).reshape(-1, 2))
    if not pts.flags.writeable:
        pts = pts.copy()  # one compiled kernel: numba types read-only arrays apart
    ball = np.asarray(ball, float).reshape(-1)[:2]
    if not np.all(np.isfinite(ball)):
        raise ValueError("pass_field needs a finite ball position")
    opp, mates = _obstacles(opponents, teammates)
    opp = opp[np.all(np.isfinite(opp), axis=1)]
    mates = mates[np.all(np.isfinite(mates), axis=1)]
    seg = _goal_frame(field) if target is None else _segment_frame(*target)
    u, v = seg[2:4], seg[4:6]
    shot_obs = np.concatenate((opp, mates))
    m = len(shot_obs)
    if m > MAX_OBSTACLES:
        raise ValueError(f"at most {MAX_OBSTACLES} robots besides the supporters")
    fo = shot_obs @ np.array([[u[0], v[0]], [u[1], v[1]]])  # (o.u, o.v)
    fr = np.full(m, p.robot_radius)
    lane_rel = shot_obs - ball
    lane_rad = np.full(m, p.robot_radius + p.ball_radius)
    lane_grow = np.zeros(m)
    lane_grow[: len(opp)] = 1.0
    prm, (_, chip, droll, droll_idx, head, dhead, dhead_idx) = _field_constants(field, p)
    n = len(pts)
    ws = workspace if workspace is not None else Workspace()
    hard, b_out, c_out, aim, shot_len, pass_len, t_pass, t_total, d_out, lane_ok, score = ws.arrays(
        n
    )
    _kernel(
        pts,
        float(ball[0]),
        float(ball[1]),
        seg,
        fo,
        fr,
        lane_rel,
        lane_rad,
        lane_grow,
        prm,
        chip,
        droll,
        droll_idx,
        head,
        dhead,
        dhead_idx,
        hard,
        b_out,
        c_out,
        aim,
        shot_len,
        pass_len,
        t_pass,
        t_total,
        d_out,
        lane_ok,
        score,
    )
    return PassField(
        points=pts,
        ball=ball.copy(),
        hard=hard.view(np.bool_),
        b=b_out,
        c=c_out,
        aim=aim,
        shot_len=shot_len,
        pass_len=pass_len,
        t_pass=t_pass,
        t_total=t_total,
        d=d_out,
        lane_ok=lane_ok.view(np.bool_),
        score=score,
        grid_shape=grid_shape,
        params=p,
    )


def world_pass_field(
    world,
    supporters: Sequence[int] = (),
    passer_id: int | None = None,
    points=None,
    params: PassFieldParams | None = None,
    pass_from=None,
    workspace: Workspace | None = None,
) -> PassField:
    """The pass field of a WorldState: a pass from the ball (or `pass_from`) on the field grid
    (or at `points`). Our robots other than the passer and the `supporters` stay put and block;
    the passer defaults to our robot nearest the ball."""
    p = params or PassFieldParams()
    ball = np.asarray(world.ball.pos, float)[:2] if pass_from is None else np.asarray(pass_from)
    if passer_id is None:
        passer_id = nearest_to(world.ours, ball)
    skip = set(supporters) | ({passer_id} if passer_id is not None else set())
    mates = [r.pos for r in world.ours if r.robot_id not in skip]
    grid_shape = None
    if points is None:
        g = field_grid(world.field, p.resolution)
        points, grid_shape = g.points, g.shape
    return pass_field(
        points,
        ball,
        world.field,
        world.positions(False),
        np.array(mates, float).reshape(-1, 2),
        p,
        grid_shape=grid_shape,
        workspace=workspace,
    )


def nearest_to(robots, point, within: float = 0.5) -> int | None:
    """Id of the robot nearest `point` if it is within `within` m (the passer), else None."""
    if not robots:
        return None
    pos = np.array([r.pos for r in robots], float).reshape(len(robots), -1)
    point = np.asarray(point, float)
    d = np.hypot(pos[:, 0] - point[0], pos[:, 1] - point[1])
    d[~(d <= within)] = np.inf  # out of reach, or NaN
    best = len(d) - 1 - int(np.argmin(d[::-1]))  # on a tie the last one, as a loop with <=
    return robots[best].robot_id if d[best] <= within else None


def params_from_dict(values: dict) -> PassFieldParams:
    """PassFieldParams with the named fields overridden (team config); unknown names raise."""
    known = {f.name for f in fields(PassFieldParams)}
    bad = set(values) - known
    if bad:
        raise ValueError(f"unknown pass field parameters: {sorted(bad)}")
    return PassFieldParams(**values)
