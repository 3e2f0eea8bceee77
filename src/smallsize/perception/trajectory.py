"""Where the ball will be: the declared ball models as a piecewise-analytic trajectory.

Flat (SSL_BallModelStraightTwoPhase, ER-Force 2016 ETDP): the ball slides with `acc_slide` until
its speed has fallen to `k_switch` times the kick speed, then rolls with `acc_roll` to rest.
Chip (SSL_BallModelChipFixedLoss, TIGERs' fixed-loss model): ballistic flight; at each touchdown
the vertical speed is multiplied by `damping_z` and the ground speed by `damping_xy_first_hop`
(first) or `damping_xy_other_hops` (later); once a hop would be lower than `min_hop_height` the
ball rolls with `acc_roll`.

Neither model turns the ball, so its ground track is one ray: a start point, a direction and a
distance travelled s(t). Each phase is a segment with constant acceleration along the ray and
vertically, so every question ("where at t", "when at this point or line", "where does it stop")
is a quadratic per segment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.geom.field import BallModel, ChipModel

GRAVITY = 9.81
_MAX_HOPS = 12


@dataclass(frozen=True)
class BallTrajectory:
    """A ball trajectory from t0 (vision clock, or team-normalized frame: see `rotated`).

    Segment i starts at seg_t[i] with distance seg_s[i], speed seg_v[i] and acceleration seg_a[i]
    along `direction`, height seg_z[i] (ball centre), vertical speed seg_vz[i] and vertical
    acceleration seg_az[i]. The last segment is the ball at rest.
    """

    t0: float
    origin: np.ndarray  # (2,) ground position at t0, m
    direction: np.ndarray  # (2,) unit vector of the ground track
    seg_t: np.ndarray
    seg_s: np.ndarray
    seg_v: np.ndarray
    seg_a: np.ndarray
    seg_z: np.ndarray
    seg_vz: np.ndarray
    seg_az: np.ndarray
    ball_radius: float = 0.0215
    chipped: bool = False

    # ----- construction ---------------------------------------------------------------------

    @classmethod
    def flat(
        cls,
        t0: float,
        pos: np.ndarray,
        vel: np.ndarray,
        model: BallModel,
        sliding: bool = False,
        v_switch: float | None = None,
        ball_radius: float = 0.0215,
    ) -> BallTrajectory:
        """A ball on the ground at `pos` with velocity `vel` (2D).

        sliding: the ball has not reached its rolling speed yet; it slides until the speed is
        v_switch (default: k_switch times the current speed, as for a fresh kick).
        """
        pos = np.asarray(pos, float)[:2]
        vel = np.asarray(vel, float)[:2]
        speed = float(math.hypot(vel[0], vel[1]))
        b = _Builder(t0, ball_radius)
        if speed > 1e-6:
            d = vel / speed
            if sliding:
                vs = model.k_switch * speed if v_switch is None else min(v_switch, speed)
                b.ground(speed, vs, model.acc_slide)
                speed = vs
            b.ground(speed, 0.0, model.acc_roll)
        else:
            d = np.array([1.0, 0.0])
        return b.build(pos, d, chipped=False)

    @classmethod
    def chip(
        cls,
        t0: float,
        pos: np.ndarray,
        vel: np.ndarray,
        model: BallModel,
        chip_model: ChipModel,
        min_hop_height: float = 0.01,
        ball_radius: float = 0.0215,
        hops_done: int = 0,
    ) -> BallTrajectory:
        """A ball in flight at `pos` (3D, centre) with velocity `vel` (3D).

        hops_done: touchdowns already behind it (selects the damping of the next one).
        """
        pos = np.asarray(pos, float)
        vel = np.asarray(vel, float)
        z = max(float(pos[2]), ball_radius)
        vz = float(vel[2])
        vxy = float(math.hypot(vel[0], vel[1]))
        d = vel[:2] / vxy if vxy > 1e-9 else np.array([1.0, 0.0])
        b = _Builder(t0, ball_radius)
        hop = hops_done
        flying = z > ball_radius + 1e-6 or vz > 0.0
        while flying and hop < hops_done + _MAX_HOPS:
            h = z - ball_radius
            t_land = (vz + math.sqrt(vz * vz + 2.0 * GRAVITY * h)) / GRAVITY
            b.flight(vxy, z, vz, t_land)
            vz_land = vz - GRAVITY * t_land
            keep = chip_model.damping_xy_first_hop if hop == 0 else chip_model.damping_xy_other_hops
            vxy *= keep
            vz = -chip_model.damping_z * vz_land
            z = ball_radius
            hop += 1
            flying = vz * vz / (2.0 * GRAVITY) >= min_hop_height
        if vxy > 1e-6:
            b.ground(vxy, 0.0, model.acc_roll)
        return b.build(pos[:2], d, chipped=True)

    # ----- evaluation -----------------------------------------------------------------------

    def _index(self, t: np.ndarray) -> np.ndarray:
        i = np.searchsorted(self.seg_t, t, side="right") - 1
        return np.clip(i, 0, len(self.seg_t) - 1)

    def distance(self, t: float | np.ndarray) -> float | np.ndarray:
        """Distance travelled along the ground track since t0 (m)."""
        ta = np.asarray(t, float)
        i = self._index(ta)
        tau = ta - self.seg_t[i]
        s = self.seg_s[i] + self.seg_v[i] * tau + 0.5 * self.seg_a[i] * tau * tau
        return float(s) if np.ndim(s) == 0 else s

    def position(self, t: float | np.ndarray) -> np.ndarray:
        """Ball centre (x, y, z) at t: shape (3,) for a scalar t, (n, 3) for an array."""
        ta = np.asarray(t, float)
        i = self._index(ta)
        tau = ta - self.seg_t[i]
        s = self.seg_s[i] + self.seg_v[i] * tau + 0.5 * self.seg_a[i] * tau * tau
        z = self.seg_z[i] + self.seg_vz[i] * tau + 0.5 * self.seg_az[i] * tau * tau
        z = np.maximum(z, self.ball_radius)
        xy = self.origin + np.multiply.outer(s, self.direction)
        return np.concatenate([xy, np.asarray(z)[..., None]], axis=-1)

    def velocity(self, t: float | np.ndarray) -> np.ndarray:
        """Ball velocity (vx, vy, vz) at t."""
        ta = np.asarray(t, float)
        i = self._index(ta)
        tau = ta - self.seg_t[i]
        v = self.seg_v[i] + self.seg_a[i] * tau
        vz = self.seg_vz[i] + self.seg_az[i] * tau
        return np.concatenate([np.multiply.outer(v, self.direction), np.asarray(vz)[..., None]], -1)

    @property
    def stop_time(self) -> float:
        """When the ball comes to rest (t0 for a ball at rest)."""
        return float(self.seg_t[-1])

    @property
    def stop_position(self) -> np.ndarray:
        """Where the ball comes to rest, (x, y)."""
        return self.origin + self.seg_s[-1] * self.direction

    @property
    def total_distance(self) -> float:
        return float(self.seg_s[-1])

    def touchdowns(self) -> list[tuple[float, np.ndarray]]:
        """(time, (x, y)) of each touchdown of a chip, in order; empty for a flat ball."""
        out = []
        for i in range(len(self.seg_t) - 1):
            if self.seg_az[i] != 0.0:
                t = float(self.seg_t[i + 1])
                out.append((t, self.origin + self.seg_s[i + 1] * self.direction))
        return out

    def in_flight(self, t: float) -> bool:
        """True while the ball is in the air (a chip's flight or hops)."""
        i = int(self._index(np.asarray(t, float)))
        return bool(self.seg_az[i] != 0.0)

    def flight_end(self) -> float:
        """When the last hop ends (t0 for a ball that does not fly)."""
        end = self.t0
        for i in range(len(self.seg_t) - 1):
            if self.seg_az[i] != 0.0:
                end = float(self.seg_t[i + 1])
        return end

    # ----- questions ------------------------------------------------------------------------

    def time_at_distance(self, s: float) -> float | None:
        """When the ball has travelled s along its track (None if it stops before)."""
        if s <= self.seg_s[0]:
            return self.t0
        if s > self.seg_s[-1] + 1e-9:
            return None
        i = int(np.searchsorted(self.seg_s, s, side="right") - 1)
        i = min(i, len(self.seg_s) - 2) if len(self.seg_s) > 1 else 0
        ds = s - self.seg_s[i]
        v, a = self.seg_v[i], self.seg_a[i]
        tau = _solve_travel(v, a, ds)
        if tau is None:
            return None
        return float(self.seg_t[i] + tau)

    def time_at_point(
        self,
        point: np.ndarray,
        radius: float = 0.0,
        max_height: float = math.inf,
    ) -> float | None:
        """First time from t0 the ball (its ground position) is within `radius` of `point`
        while its centre is no higher than `max_height`; None when it never is.

        radius 0 asks when the ball passes closest to the point, if its track goes through it
        within 1 mm.
        """
        p = np.asarray(point, float)[:2] - self.origin
        along = float(p @ self.direction)
        lat = abs(float(p[0] * self.direction[1] - p[1] * self.direction[0]))
        if radius <= 0.0:
            if lat > 1e-3:
                return None
            s_in = s_out = along
        else:
            if lat > radius:
                return None
            half = math.sqrt(radius * radius - lat * lat)
            s_in, s_out = along - half, along + half
        if s_out < 0.0 or s_in > self.seg_s[-1] + 1e-9:
            return None
        t_in = self.time_at_distance(max(s_in, 0.0))
        if t_in is None:
            return None
        if math.isinf(max_height):
            return t_in
        t_out = self.time_at_distance(s_out)
        return self._first_low(t_in, math.inf if t_out is None else t_out, max_height)

    def time_at_line(self, a: np.ndarray, b: np.ndarray, segment: bool = True) -> float | None:
        """When the ball's ground track crosses the line through a and b (only between them
        when `segment`); None when it does not reach it."""
        a = np.asarray(a, float)[:2]
        b = np.asarray(b, float)[:2]
        e = b - a
        d = self.direction
        den = d[0] * e[1] - d[1] * e[0]
        if abs(den) < 1e-12:
            return None
        w = a - self.origin
        s = (w[0] * e[1] - w[1] * e[0]) / den
        u = (w[0] * d[1] - w[1] * d[0]) / den
        if s < -1e-9 or (segment and not -1e-9 <= u <= 1.0 + 1e-9):
            return None
        return self.time_at_distance(max(s, 0.0))

    def _first_low(self, t_lo: float, t_hi: float, max_height: float) -> float | None:
        """First t in [t_lo, t_hi] with height <= max_height."""
        if self.position(t_lo)[2] <= max_height:
            return t_lo
        n = len(self.seg_t)
        for i in range(int(self._index(np.asarray(t_lo))), n):
            start = max(float(self.seg_t[i]), t_lo)
            end = float(self.seg_t[i + 1]) if i + 1 < n else math.inf
            if start > t_hi:
                return None
            if self.seg_az[i] == 0.0:
                return start if self.seg_z[i] <= max_height else None
            # z(tau) = z0 + vz tau - g/2 tau^2 <= H once past the larger root
            z0, vz, az = self.seg_z[i], self.seg_vz[i], self.seg_az[i]
            disc = vz * vz - 2.0 * az * (z0 - max_height)
            if disc < 0:
                return start  # never above H in this segment
            root = (-vz - math.sqrt(disc)) / az  # the later crossing (az < 0)
            t_cross = float(self.seg_t[i]) + root
            if t_cross <= end and t_cross <= t_hi:
                return max(t_cross, start)
        return None

    # ----- frames ---------------------------------------------------------------------------

    def rotated(self) -> BallTrajectory:
        """The same trajectory turned by 180 degrees about the origin (team normalization)."""
        return BallTrajectory(
            self.t0,
            -self.origin,
            -self.direction,
            self.seg_t,
            self.seg_s,
            self.seg_v,
            self.seg_a,
            self.seg_z,
            self.seg_vz,
            self.seg_az,
            self.ball_radius,
            self.chipped,
        )


class _Builder:
    """Appends segments in time order."""

    def __init__(self, t0: float, radius: float) -> None:
        self.t = t0
        self.s = 0.0
        self.radius = radius
        self.rows: list[tuple[float, float, float, float, float, float, float]] = []

    def ground(self, v0: float, v1: float, acc: float) -> None:
        """Decelerate on the ground from v0 to v1 at acc (< 0)."""
        if v0 <= v1 + 1e-12:
            return
        dec = -acc if acc < 0 else acc
        if dec <= 1e-9:  # no friction: it never stops; cap at one hour
            dur = 3600.0
            dec = 0.0
        else:
            dur = (v0 - v1) / dec
        self.rows.append((self.t, self.s, v0, -dec, self.radius, 0.0, 0.0))
        self.t += dur
        self.s += v0 * dur - 0.5 * dec * dur * dur

    def flight(self, vxy: float, z: float, vz: float, dur: float) -> None:
        self.rows.append((self.t, self.s, vxy, 0.0, z, vz, -GRAVITY))
        self.t += dur
        self.s += vxy * dur

    def build(self, pos: np.ndarray, direction: np.ndarray, chipped: bool) -> BallTrajectory:
        rows = [*self.rows, (self.t, self.s, 0.0, 0.0, self.radius, 0.0, 0.0)]
        cols = np.array(rows, float).T
        t0 = rows[0][0]
        return BallTrajectory(
            t0,
            np.array(pos, float),
            np.array(direction, float),
            *cols,
            ball_radius=self.radius,
            chipped=chipped,
        )


def _solve_travel(v: float, a: float, ds: float) -> float | None:
    """tau >= 0 with v tau + a tau^2 / 2 = ds (the first one), or None."""
    if ds <= 0.0:
        return 0.0
    if abs(a) < 1e-12:
        return ds / v if v > 1e-12 else None
    disc = v * v + 2.0 * a * ds
    if disc < 0.0:
        return None if disc < -1e-9 else -v / a
    return (-v + math.sqrt(disc)) / a if a > 0 else (v - math.sqrt(disc)) / (-a)
