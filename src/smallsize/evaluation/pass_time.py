"""Pass and shot times from the declared ball models (not a constant speed).

Flat balls follow the straight two-phase model (`BallModel`: slide at |acc_slide| until the speed
is k_switch times the kick speed, then roll at |acc_roll|); chipped balls the fixed-loss chip
model (`ChipModel`: ballistic flight, at each touchdown the vertical speed times damping_z and the
ground speed times the first-hop or later-hop damping, rolling once a hop would be lower than
`min_hop_height`). The same models as perception's `BallTrajectory`, written as closed forms
(flat) and as a table over kick speeds (chip) so the pass fields can evaluate them at thousands
of points per frame inside numba.

Accelerations are passed as magnitudes (> 0) to the kernels; the public functions take the
declared models, whose accelerations are negative.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from smallsize.geom.field import BallModel, ChipModel

__all__ = [
    "GRAVITY",
    "ChipTable",
    "chip_table",
    "flat_kick_for_arrival",
    "flat_speed_at",
    "flat_time",
]

GRAVITY = 9.81
_INF = math.inf


def _mags(model: BallModel) -> tuple[float, float, float]:
    return abs(float(model.acc_slide)), abs(float(model.acc_roll)), float(model.k_switch)


# ----- flat balls: closed forms -----------------------------------------------------------------


@numba.njit(cache=True, inline="always")
def flat_time_nb(s, v0, a_s, a_r, ks):
    """Seconds a flat ball kicked at v0 (sliding, no spin) needs to travel s; inf if it stops."""
    if s <= 0.0:
        return 0.0
    if v0 <= 0.0:
        return _INF
    v1 = ks * v0
    if ks >= 1.0:
        s1 = 0.0
        t1 = 0.0
        v1 = v0
    elif a_s <= 0.0:
        return s / v0  # slides forever at v0 (never reaches the rolling speed)
    else:
        s1 = (v0 * v0 - v1 * v1) / (2.0 * a_s)
        if s <= s1:
            return (v0 - math.sqrt(max(v0 * v0 - 2.0 * a_s * s, 0.0))) / a_s
        t1 = (v0 - v1) / a_s
    ds = s - s1
    if a_r <= 0.0:
        return t1 + ds / v1 if v1 > 0.0 else _INF
    disc = v1 * v1 - 2.0 * a_r * ds
    if disc < 0.0:
        return _INF
    return t1 + (v1 - math.sqrt(disc)) / a_r


@numba.njit(cache=True, inline="always")
def flat_speed_nb(s, v0, a_s, a_r, ks):
    """Ground speed of that ball after travelling s (0 where it has stopped)."""
    if v0 <= 0.0:
        return 0.0
    if s <= 0.0:
        return v0
    v1 = ks * v0
    if ks >= 1.0:
        s1 = 0.0
        v1 = v0
    elif a_s <= 0.0:
        return v0
    else:
        s1 = (v0 * v0 - v1 * v1) / (2.0 * a_s)
        if s <= s1:
            return math.sqrt(max(v0 * v0 - 2.0 * a_s * s, 0.0))
    return math.sqrt(max(v1 * v1 - 2.0 * a_r * (s - s1), 0.0))


@numba.njit(cache=True, inline="always")
def kick_for_arrival_nb(s, va, a_s, a_r, ks):
    """Kick speed that makes a flat ball arrive s away at speed va (two-phase model)."""
    s = max(s, 0.0)
    va = max(va, 0.0)
    v0 = math.sqrt(va * va + 2.0 * a_s * s)
    if ks >= 1.0 or va >= ks * v0:
        if ks >= 1.0:
            return math.sqrt(va * va + 2.0 * a_r * s)
        return v0  # arrives while still sliding
    # Arrives rolling: v0^2 (ks^2 + a_r (1 - ks^2) / a_s) = va^2 + 2 a_r s.
    denom = ks * ks + a_r * (1.0 - ks * ks) / max(a_s, 1e-9)
    return math.sqrt((va * va + 2.0 * a_r * s) / denom)


@numba.njit(cache=True, inline="always")
def flat_pass_nb(s, va, vmax, a_s, a_r, ks):
    """(kick speed, time, arrival speed) of a flat pass over s kicked to arrive at va, the kick
    capped at vmax. Without the cap the time is a closed form in the two speeds (no root)."""
    if ks < 1.0 and a_s > 0.0 and a_r > 0.0 and s > 0.0:
        va2 = va * va
        if va2 >= ks * ks * (va2 + 2.0 * a_s * s):  # arrives still sliding
            v0 = math.sqrt(va2 + 2.0 * a_s * s)
            if v0 <= vmax:
                return v0, (v0 - va) / a_s, va
        else:
            denom = ks * ks + a_r * (1.0 - ks * ks) / a_s
            v0 = math.sqrt((va2 + 2.0 * a_r * s) / denom)
            if v0 <= vmax:
                return v0, (v0 - ks * v0) / a_s + (ks * v0 - va) / a_r, va
    else:
        v0 = kick_for_arrival_nb(s, va, a_s, a_r, ks)
        if v0 <= vmax:
            return v0, flat_time_nb(s, v0, a_s, a_r, ks), flat_speed_nb(s, v0, a_s, a_r, ks)
    return vmax, flat_time_nb(s, vmax, a_s, a_r, ks), flat_speed_nb(s, vmax, a_s, a_r, ks)


@numba.njit(cache=True)
def _flat_time_many(s, v0, a_s, a_r, ks):
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        out[i] = flat_time_nb(s[i], v0[i], a_s, a_r, ks)
    return out


@numba.njit(cache=True)
def _flat_speed_many(s, v0, a_s, a_r, ks):
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        out[i] = flat_speed_nb(s[i], v0[i], a_s, a_r, ks)
    return out


@numba.njit(cache=True)
def _kick_many(s, va, a_s, a_r, ks):
    out = np.empty(s.shape[0])
    for i in range(s.shape[0]):
        out[i] = kick_for_arrival_nb(s[i], va[i], a_s, a_r, ks)
    return out


def _pair(a, b) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]]:
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    shape = a.shape
    return np.ascontiguousarray(a.ravel()), np.ascontiguousarray(b.ravel()), shape


def _out(x: np.ndarray, shape: tuple[int, ...]):
    return float(x[0]) if shape == () else x.reshape(shape)


def flat_time(distance, kick_speed, model: BallModel):
    """Seconds a flat kick of `kick_speed` (m/s) needs to cover `distance` (m); inf where the
    ball stops first. Broadcasts over arrays."""
    s, v, shape = _pair(distance, kick_speed)
    return _out(_flat_time_many(s, v, *_mags(model)), shape)


def flat_speed_at(distance, kick_speed, model: BallModel):
    """Ground speed (m/s) of a flat kick of `kick_speed` once it has covered `distance`."""
    s, v, shape = _pair(distance, kick_speed)
    return _out(_flat_speed_many(s, v, *_mags(model)), shape)


def flat_kick_for_arrival(distance, arrival_speed, model: BallModel):
    """Kick speed (m/s) so a flat ball arrives `distance` away at `arrival_speed` (uncapped)."""
    s, va, shape = _pair(distance, arrival_speed)
    return _out(_kick_many(s, va, *_mags(model)), shape)


# ----- chipped balls: a table over kick speeds --------------------------------------------------

# Columns of the chip table (one row per kick speed, speeds increasing).
(
    C_SPEED,  # 3D kick speed, m/s
    C_VXY,  # ground speed in the first flight
    C_VZ,  # vertical speed at the kick
    C_D1,  # m, first touchdown
    C_T1,  # s, first touchdown
    C_SUP,  # m, where the ball rises above the clear height (first flight); nan if never
    C_SDN,  # m, where it falls below it again
    C_DROLL,  # m, where the hops end and the ball rolls
    C_TROLL,  # s, when it starts rolling
    C_VROLL,  # m/s, ground speed when it starts rolling
    C_DHEAD,  # m, where the falling ball passes the header height (first flight); nan if never
    C_THEAD,  # s, when it does
    C_DSTOP,  # m, where it comes to rest
) = range(13)
N_CHIP_COLS = 13


@dataclass(frozen=True)
class ChipTable:
    """Chip kicks at one elevation over a range of kick speeds (rows: speed increasing).

    Every distance column (first touchdown, roll start, header crossing, rest) grows with the
    kick speed, so a point's row is a search in one column.
    """

    angle_deg: float
    clear_height: float  # m, ball centre height that passes over a robot
    header_height: float  # m, ball centre height of a header (half the robot's height)
    rows: np.ndarray  # (n, N_CHIP_COLS)

    def column(self, index: int) -> np.ndarray:
        return self.rows[:, index]


def _crossings(vz: float, z0: float, height: float) -> tuple[float, float] | None:
    """Times (rising, falling) at which a ball at z0 thrown up at vz passes `height`."""
    disc = vz * vz - 2.0 * GRAVITY * (height - z0)
    if disc < 0.0:
        return None
    root = math.sqrt(disc)
    return (vz - root) / GRAVITY, (vz + root) / GRAVITY


def chip_table(
    model: BallModel,
    chip: ChipModel,
    angle_deg: float = 45.0,
    min_speed: float = 0.8,
    max_speed: float = 3.0,
    n: int = 96,
    clear_height: float = 0.15 + 0.0215 + 0.02,
    header_height: float = 0.075,
    ball_radius: float = 0.0215,
    min_hop_height: float = 0.01,
    max_hops: int = 12,
) -> ChipTable:
    """The chip kicks of `n` speeds in [min_speed, max_speed] at `angle_deg` (3D speed)."""
    if not 0.0 < angle_deg < 90.0:
        raise ValueError("chip angle must be within (0, 90) degrees")
    if not 0.0 < min_speed < max_speed:
        raise ValueError("need 0 < min_speed < max_speed")
    a_r = abs(float(model.acc_roll))
    ang = math.radians(angle_deg)
    rows = np.full((n, N_CHIP_COLS), np.nan)
    r = ball_radius
    for i, v in enumerate(np.linspace(min_speed, max_speed, n)):
        vxy, vz = v * math.cos(ang), v * math.sin(ang)
        t1 = 2.0 * vz / GRAVITY  # from the ground back to the ground
        row = rows[i]
        row[C_SPEED], row[C_VXY], row[C_VZ] = v, vxy, vz
        row[C_D1], row[C_T1] = vxy * t1, t1
        up = _crossings(vz, r, clear_height)
        if up is not None:
            row[C_SUP], row[C_SDN] = vxy * max(up[0], 0.0), vxy * up[1]
        head = _crossings(vz, r, header_height)
        if head is not None:
            row[C_DHEAD], row[C_THEAD] = vxy * head[1], head[1]
        # Hops (the same loop as perception's BallTrajectory.chip).
        s, t, g_v, g_vz, hop = 0.0, 0.0, vxy, vz, 0
        flying = True
        while flying and hop < max_hops:
            dur = 2.0 * g_vz / GRAVITY
            s += g_v * dur
            t += dur
            g_v *= chip.damping_xy_first_hop if hop == 0 else chip.damping_xy_other_hops
            g_vz *= chip.damping_z
            hop += 1
            flying = g_vz * g_vz / (2.0 * GRAVITY) >= min_hop_height
        row[C_DROLL], row[C_TROLL], row[C_VROLL] = s, t, g_v
        row[C_DSTOP] = s + (g_v * g_v / (2.0 * a_r) if a_r > 0 else math.inf)
    return ChipTable(float(angle_deg), float(clear_height), float(header_height), rows)
