"""The ball's contact with the carpet: Coulomb sliding, rolling resistance, fixed-loss hops.

MuJoCo handles the ball's contacts with robots and walls; this model handles the carpet, as a
rigid-body contact that MuJoCo's soft contacts get wrong for a small sliding sphere (they make it
hop). It acts through forces and torques on the ball body, so spin is real: a kicked ball slides
until its contact point stops slipping, which for a solid sphere happens at 5/7 of the kick speed;
that is the declared k_switch, not a parameter of this model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

GRAVITY = 9.81


@dataclass(frozen=True)
class BallGroundParams:
    """The carpet as the ball feels it. Units: m/s^2 and ratios."""

    # Sliding deceleration mu_slide * g (ER-Force measured mu = 0.35 on their carpet).
    acc_slide: float = 0.35 * GRAVITY
    # Rolling resistance as a deceleration (ER-Force: 0.35 m/s^2).
    acc_roll: float = 0.35
    # Fixed-loss hops (ER-Force sim values): kept fraction of vxy and of vz at each touchdown.
    damping_xy_first_hop: float = 0.715
    damping_xy_other_hops: float = 0.85
    damping_z: float = 0.566
    # A hop lower than this ends the flight: the ball rolls from then on.
    min_hop_height: float = 0.01


@dataclass(frozen=True)
class GroundAction:
    """Force and torque (world frame, at the ball centre) to apply, valid for `duration` s."""

    force: tuple[float, float, float]
    torque: tuple[float, float, float]
    duration: float  # time until the contact regime changes (inf when it never does)


def slip_velocity(vx: float, vy: float, wx: float, wy: float, r: float) -> tuple[float, float]:
    """Velocity of the ball's lowest point; zero when it rolls without slipping."""
    return vx - r * wy, vy + r * wx


def ground_action(
    vel: tuple[float, float],
    omega: tuple[float, float],
    mass: float,
    inertia: float,
    r: float,
    p: BallGroundParams,
) -> GroundAction:
    """What the carpet does to a ball resting on it with these velocities."""
    vx, vy = vel
    ux, uy = slip_velocity(vx, vy, omega[0], omega[1], r)
    u = math.hypot(ux, uy)
    support = mass * GRAVITY
    # The slip decays at acc_slide * (1 + m r^2 / I): linear braking plus spin-up.
    slip_decay = p.acc_slide * (1.0 + mass * r * r / inertia)
    if u > 1e-6 and u > slip_decay * 1e-4:
        fx, fy = -mass * p.acc_slide * ux / u, -mass * p.acc_slide * uy / u
        # Friction acts at the contact point (0, 0, -r): torque = r_c x F.
        return GroundAction((fx, fy, support), (r * fy, -r * fx, 0.0), u / slip_decay)
    speed = math.hypot(vx, vy)
    if speed < 1e-6:
        return GroundAction((0.0, 0.0, support), (0.0, 0.0, 0.0), math.inf)
    ax, ay = -p.acc_roll * vx / speed, -p.acc_roll * vy / speed
    # Keep rolling: the spin slows down with the ball (dw_y = dv_x / r, dw_x = -dv_y / r).
    torque = (inertia * (-ay / r), inertia * (ax / r), 0.0)
    return GroundAction((mass * ax, mass * ay, support), torque, speed / p.acc_roll)


def rolling_spin(vx: float, vy: float, r: float) -> tuple[float, float]:
    """Spin (wx, wy) of a ball rolling without slipping at (vx, vy)."""
    return -vy / r, vx / r


def time_to_touchdown(z: float, vz: float, r: float) -> float:
    """Time until a ball in flight comes down to the carpet (ballistic)."""
    h = max(z - r, 0.0)
    return (vz + math.sqrt(vz * vz + 2.0 * GRAVITY * h)) / GRAVITY


def bounce(
    vel: tuple[float, float, float], hop: int, p: BallGroundParams
) -> tuple[tuple[float, float, float], bool]:
    """Velocity after touching down (hop = 0 for the first), and whether the ball keeps flying."""
    vx, vy, vz = vel
    keep = p.damping_xy_first_hop if hop == 0 else p.damping_xy_other_hops
    vz_out = -p.damping_z * vz
    flying = vz_out * vz_out / (2 * GRAVITY) >= p.min_hop_height
    return (vx * keep, vy * keep, vz_out if flying else 0.0), flying
