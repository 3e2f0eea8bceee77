"""Motion control: time-optimal trapezoidal (bang-bang with cruise) profiles.

One axis: from position 0 with velocity v0 to rest at x, with |v| <= v_max and |a| <= a_max, the
fastest motion accelerates (or brakes) at a_max, cruises at v_max if it gets there, and brakes at
a_max to stop exactly at x. When v0 points away from x, or is too fast to stop before x, the
profile first brakes to rest and then comes back; when v0 exceeds v_max (a speed limit that has
just dropped, as when STOP starts) it first brakes down to v_max.

Two axes are synchronized as Purwin & D'Andrea do (and TIGERs' BangBangTrajectory2D): the x axis
gets the limits a*cos(alpha), v*cos(alpha) and the y axis a*sin(alpha), v*sin(alpha), and alpha is
bisected until both axes take the same time. Both then arrive together, so the robot moves along
a natural curve and the combined acceleration and speed never exceed the robot's limits.

The command for the next frame is the velocity the profile reaches at the end of that frame
(the robot's firmware ramps toward it within the frame), and the angular velocity likewise from
a one-axis profile on the heading error. Scalar math only: these run once per robot per frame,
the hot ones compiled with numba.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

__all__ = [
    "MotionLimits",
    "MotionParams",
    "Profile1D",
    "Profile2D",
    "profile_1d",
    "profile_2d",
]


@dataclass(frozen=True)
class MotionLimits:
    """What one robot can do (SI). Defaults: ER-Force generation 2020, the simulator's robot."""

    max_speed: float = 2.5  # m/s
    # m/s^2, the weaker of forward (7) and sideways (6): reachable in every direction
    max_accel: float = 6.0
    max_brake: float = 6.0  # m/s^2, likewise for braking
    max_angular_speed: float = 6.0  # rad/s
    max_angular_accel: float = 60.0  # rad/s^2
    radius: float = 0.09  # m, the rules' robot radius

    @classmethod
    def from_spec(cls, spec) -> MotionLimits:
        """From any object with RobotSpec's field names (the simulator's, or a robot config)."""
        return cls(
            max_speed=spec.max_speed,
            max_accel=min(spec.acc_forward, spec.acc_sideways),
            max_brake=min(spec.brake_forward, spec.brake_sideways),
            max_angular_speed=spec.max_angular_speed,
            max_angular_accel=spec.acc_angular,
            radius=spec.radius,
        )


@dataclass(frozen=True)
class MotionParams:
    """How much of the robot's capability the profiles plan with, and when a target counts."""

    # Share of max_accel/max_brake that profiles plan with: the rest absorbs tracking error,
    # so the robot can always follow what was planned (CMDragons used a_factor 1.1 the other way).
    accel_fraction: float = 0.85
    # Share of max_speed planned with (normal play; a rule speed limit comes on top).
    speed_fraction: float = 1.0
    angular_accel_fraction: float = 0.6  # turning hard disturbs the translation
    angular_speed_fraction: float = 0.9
    # Most root-finding steps for the axis synchronization (it usually needs 3-6 to match the
    # axes' durations within 0.1 ms).
    sync_iterations: int = 14
    # Speed at an intermediate waypoint, as a share of the cruise speed, scaled by how straight
    # the path goes on there: (1 + cos(turn)) / 2 of this (full speed straight on, 0 when it
    # doubles back).
    corner_speed_fraction: float = 1.0


# ----- one axis ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Profile1D:
    """Phases (duration s, acceleration m/s^2) from (x0, v0): a bang-bang-cruise profile."""

    x0: float
    v0: float
    phases: tuple[tuple[float, float], ...]

    @property
    def duration(self) -> float:
        return sum(d for d, _ in self.phases)

    def state(self, t: float) -> tuple[float, float]:
        """(position, velocity) at time t (rest at the end once the profile is over)."""
        x, v = self.x0, self.v0
        for dur, acc in self.phases:
            if t <= 0.0:
                break
            h = dur if t > dur else t
            x += v * h + 0.5 * acc * h * h
            v += acc * h
            t -= h
        return x, v

    def velocity(self, t: float) -> float:
        return self.state(t)[1]


@numba.njit(cache=True)
def _rest_to_rest_into(x, v_max, a, d, acc, n):
    """Phases from rest to rest over x >= 0, appended to d, acc from index n; the new count."""
    if x <= 0.0:
        return n
    if x * a <= v_max * v_max:  # triangle: the peak speed sqrt(a x) stays below v_max
        t = math.sqrt(x / a)
        d[n], acc[n], d[n + 1], acc[n + 1] = t, a, t, -a
        return n + 2
    t_acc = v_max / a
    d[n], acc[n] = t_acc, a
    d[n + 1], acc[n + 1] = x / v_max - t_acc, 0.0
    d[n + 2], acc[n + 2] = t_acc, -a
    return n + 3


@numba.njit(cache=True)
def _phases_into(x, v0, v_max, a, d, acc):
    """Time-optimal phases (duration d, acceleration acc; at most 4) from (0, v0) to rest at x,
    for x >= 0 (mirror beforehand); returns how many."""
    if v0 < 0.0:
        # Moving away: stop first (covering v0^2 / 2a the wrong way), then rest-to-rest.
        d[0], acc[0] = -v0 / a, a
        return _rest_to_rest_into(x + v0 * v0 / (2.0 * a), v_max, a, d, acc, 1)
    d_stop = v0 * v0 / (2.0 * a)
    if d_stop >= x - 1e-12:
        # Cannot stop before x: brake to rest (overshooting by d_stop - x), then come back.
        d[0], acc[0] = v0 / a, -a
        n = _rest_to_rest_into(d_stop - x, v_max, a, d, acc, 1)
        for i in range(1, n):
            acc[i] = -acc[i]
        return n
    if v0 > v_max:
        # Too fast for the limit: brake down to v_max, cruise, brake to rest.
        d[0], acc[0] = (v0 - v_max) / a, -a
        d[1], acc[1] = (x - d_stop) / v_max, 0.0
        d[2], acc[2] = v_max / a, -a
        return 3
    v_peak_sq = a * x + 0.5 * v0 * v0  # accelerate to v_peak, then brake: covers exactly x
    if v_peak_sq <= v_max * v_max:
        v_peak = math.sqrt(v_peak_sq)
        d[0], acc[0], d[1], acc[1] = (v_peak - v0) / a, a, v_peak / a, -a
        return 2
    d[0], acc[0] = (v_max - v0) / a, a
    d[1] = (x - (v_max * v_max - v0 * v0) / (2.0 * a) - v_max * v_max / (2.0 * a)) / v_max
    acc[1] = 0.0
    d[2], acc[2] = v_max / a, -a
    return 3


def _phases(x: float, v0: float, v_max: float, a: float) -> list[tuple[float, float]]:
    """Time-optimal phases from (0, v0) to rest at x, for x >= 0 (mirror beforehand)."""
    d, acc = np.empty(4), np.empty(4)
    n = _phases_into(float(x), float(v0), float(v_max), float(a), d, acc)
    return [(float(d[i]), float(acc[i])) for i in range(n)]


def profile_1d(x0: float, v0: float, x_target: float, v_max: float, a_max: float) -> Profile1D:
    """The time-optimal profile from (x0, v0) to rest at x_target within v_max and a_max."""
    if v_max <= 0.0 or a_max <= 0.0:
        raise ValueError("v_max and a_max must be positive")
    dx = x_target - x0
    if dx < 0.0 or (dx == 0.0 and v0 < 0.0):
        phases = tuple((d, -acc) for d, acc in _phases(-dx, -v0, v_max, a_max))
    else:
        phases = tuple(_phases(dx, v0, v_max, a_max))
    return Profile1D(x0, v0, tuple((d, acc) for d, acc in phases if d > 0.0))


@numba.njit(cache=True)
def _rest_to_rest_time(x: float, v_max: float, a: float) -> float:
    if x <= 0.0:
        return 0.0
    if x * a <= v_max * v_max:
        return 2.0 * math.sqrt(x / a)
    return x / v_max + v_max / a


@numba.njit(cache=True)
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


# ----- two axes ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Profile2D:
    """Two synchronized axis profiles (x and y in the world frame)."""

    x: Profile1D
    y: Profile1D
    alpha: float  # the split of the limits: x gets cos(alpha), y sin(alpha)

    @property
    def duration(self) -> float:
        return max(self.x.duration, self.y.duration)

    def state(self, t: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """((x, y), (vx, vy)) at time t."""
        px, vx = self.x.state(t)
        py, vy = self.y.state(t)
        return (px, py), (vx, vy)

    def velocity(self, t: float) -> tuple[float, float]:
        return self.x.velocity(t), self.y.velocity(t)


@numba.njit(cache=True)
def _log_ratio(a: float, b: float) -> float:
    """log(a / b), kept finite for zero durations."""
    return math.log(max(a, 1e-12) / max(b, 1e-12))


@numba.njit(cache=True)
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


def profile_2d(
    pos: tuple[float, float],
    vel: tuple[float, float],
    target: tuple[float, float],
    v_max: float,
    a_max: float,
    iterations: int = 14,
    tolerance: float = 1e-5,
) -> Profile2D:
    """Time-optimal 2D motion to rest at target, axes synchronized (Purwin & D'Andrea).

    alpha is where t_x(alpha) = t_y(alpha) (t_x grows with alpha: the x axis gets less of the
    limits). The root of f = log(t_x / t_y), which is smooth and of moderate size even where one
    axis gets almost nothing, is found by false position with the Illinois correction: a handful
    of evaluations reach |f| < tolerance (a relative time difference); `iterations` bounds them.
    When t_x <= t_y throughout, or t_x >= t_y (an axis with nothing to do), the other axis gets
    everything. Where an axis's time jumps with alpha (its initial speed above its share of
    v_max, so that it must brake, and braking more gently can overshoot), no exact split exists
    and the axes end close to, but not exactly at, the same time.
    """
    alpha = _sync_alpha(
        target[0] - pos[0], target[1] - pos[1], vel[0], vel[1], v_max, a_max, iterations, tolerance
    )
    c, s = math.cos(alpha), math.sin(alpha)
    return Profile2D(
        profile_1d(pos[0], vel[0], target[0], v_max * c, a_max * c),
        profile_1d(pos[1], vel[1], target[1], v_max * s, a_max * s),
        alpha,
    )


@numba.njit(cache=True)
def _velocity_after(x, v0, v_max, a, t):
    """(velocity at t, total duration) of the 1D profile from (0, v0) to rest at x."""
    flip = x < 0.0 or (x == 0.0 and v0 < 0.0)
    if flip:
        x, v0 = -x, -v0
    d, acc = np.empty(4), np.empty(4)
    n = _phases_into(x, v0, v_max, a, d, acc)
    v, total = v0, 0.0
    for i in range(n):
        if t > 0.0:
            h = d[i] if t > d[i] else t
            v += acc[i] * h
            t -= h
        total += d[i]
    return (-v if flip else v), total


@numba.njit(cache=True)
def _profile_after(dx, dy, v0x, v0y, v_max, a_max, dt, iterations):
    """(vx, vy, duration): the synchronized profile's velocity after dt, and its length."""
    alpha = _sync_alpha(dx, dy, v0x, v0y, v_max, a_max, iterations, 1e-5)
    c, s = math.cos(alpha), math.sin(alpha)
    vx, tx = _velocity_after(dx, v0x, v_max * c, a_max * c, dt)
    vy, ty = _velocity_after(dy, v0y, v_max * s, a_max * s, dt)
    return vx, vy, max(tx, ty)


def next_velocity(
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
    for a robot still faster than that, at its speed less one frame of braking). Compiled: the
    navigator runs it for every robot every frame.
    """
    vx, vy, duration = _profile_after(
        float(target[0]) - float(pos[0]),
        float(target[1]) - float(pos[1]),
        float(vel[0]),
        float(vel[1]),
        float(v_max),
        float(a_max),
        float(dt),
        int(iterations),
    )
    if duration <= dt:
        return 0.0, 0.0
    # In Python: CPython's math.hypot rounds differently from the C library's (numba's).
    speed = math.hypot(vx, vy)
    cap = max(v_max, math.hypot(vel[0], vel[1]) - a_max * dt)
    if speed > cap:
        vx, vy = vx * cap / speed, vy * cap / speed
    return vx, vy


@numba.njit(cache=True)
def _angular_velocity(err, omega, w_max, alpha_max, dt):
    """`profile_1d(0, omega, err, w_max, alpha_max)`'s velocity after dt, or its last-frame
    special case: the same phases (those of positive duration), without building them."""
    flip = err < 0.0 or (err == 0.0 and omega < 0.0)
    x, v = (-err, -omega) if flip else (err, omega)
    d, acc = np.empty(4), np.empty(4)
    n = _phases_into(x, v, w_max, alpha_max, d, acc)
    total, t = 0.0, dt
    for i in range(n):
        if d[i] > 0.0:
            total += d[i]
            if t > 0.0:
                h = d[i] if t > d[i] else t
                v += acc[i] * h
                t -= h
    if total <= dt:
        return 0.0 if abs(err) < 1e-3 else max(-w_max, min(w_max, err / dt))
    return -v if flip else v


def next_angular_velocity(
    heading: float, omega: float, target: float, w_max: float, alpha_max: float, dt: float
) -> float:
    """Angular velocity to command now, from the profile on the (wrapped) heading error."""
    if w_max <= 0.0 or alpha_max <= 0.0:
        raise ValueError("v_max and a_max must be positive")
    err = math.remainder(float(target) - float(heading), 2.0 * math.pi)
    return _angular_velocity(err, float(omega), float(w_max), float(alpha_max), float(dt))
