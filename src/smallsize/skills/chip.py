"""Chip kicks: which speed and elevation send the ball over blockers to a receiver, or over a
header robot at half its height (seed paper IV-B, V-B).

The chipped ball flies ballistically, then hops with fixed losses and rolls (the declared chip
model, field.chip_model); `BallTrajectory.chip` predicts it. The simulated chip kicker gives at
most 3 m/s (3D), so a chip flies at most about 0.9 m before its first touchdown: chips pass over
nearby blockers and then roll on to the receiver; headers are short passes.

No state machine here: chips are kicked by `KickBall` with an elevation; these functions only
choose the chip.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.geom.field import BallModel, ChipModel
from smallsize.perception.trajectory import GRAVITY, BallTrajectory
from smallsize.skills.ball import BALL_RADIUS, ROBOT_RADIUS
from smallsize.skills.base import MAX_CHIP

__all__ = [
    "ChipParams",
    "ChipPlan",
    "blockers_along",
    "chip_trajectory",
    "plan_chip",
    "plan_header_chip",
]


@dataclass(frozen=True)
class ChipParams:
    max_speed: float = MAX_CHIP  # m/s, 3D: the kicker's strongest chip
    # Ball centre height (m) that clears a robot (0.15 m) with room for the chip's spread.
    clear_height: float = 0.15 + BALL_RADIUS + 0.02
    # Ball speed (m/s) wanted where it reaches the receiver: slow enough to take.
    max_arrival: float = 1.8
    angles_deg: tuple[float, ...] = (45.0, 40.0, 50.0, 35.0, 55.0, 60.0)
    # An opponent nearer than this (m) to the pass line blocks a flat pass.
    block_distance: float = 0.25
    header_height: float = 0.075  # m, ball centre at half the robot's height


DEFAULT = ChipParams()


@dataclass(frozen=True)
class ChipPlan:
    speed: float  # m/s, 3D kicker speed
    angle_deg: float  # elevation
    first_touchdown: float  # m from the kick point
    arrival_time: float | None  # s until the ball reaches the target distance
    arrival_speed: float  # m/s there
    in_flight_at_target: bool


def chip_trajectory(speed: float, angle_deg: float, model: BallModel, chip: ChipModel):
    """The chip's trajectory from the origin along +x (t0 = 0)."""
    a = math.radians(angle_deg)
    vel = np.array([speed * math.cos(a), 0.0, speed * math.sin(a)])
    return BallTrajectory.chip(0.0, np.array([0.0, 0.0, BALL_RADIUS]), vel, model, chip)


def plan_chip(
    distance: float,
    model: BallModel,
    chip: ChipModel,
    clear_at: tuple[float, ...] = (),
    params: ChipParams = DEFAULT,
) -> ChipPlan | None:
    """The chip that reaches `distance` soonest while clearing robots at the distances
    `clear_at` (m along the pass), coming down before `distance` and arriving there on the
    ground no faster than `max_arrival`; None when no chip within the kicker's strength does."""
    best = None
    for angle in params.angles_deg:
        for speed in np.linspace(1.2, params.max_speed, 19):
            traj = chip_trajectory(float(speed), angle, model, chip)
            downs = traj.touchdowns()
            if not downs:
                continue
            first = float(downs[0][1][0])
            if first >= distance:
                break  # stronger chips come down later still
            if not all(_clears(traj, c, first, params.clear_height) for c in clear_at):
                continue
            t = traj.time_at_distance(distance)
            if t is None:
                continue  # stops short: try stronger
            if traj.in_flight(t):
                break  # it must roll by the time it reaches the receiver
            v = float(np.linalg.norm(traj.velocity(t)[:2]))
            if v > params.max_arrival:
                break  # stronger chips only arrive faster
            plan = ChipPlan(float(speed), angle, first, t, v, traj.in_flight(t))
            if best is None or plan.arrival_time < best.arrival_time:
                best = plan
    return best


def _clears(traj, at: float, first_touchdown: float, height: float) -> bool:
    """The ball passes over a robot centred `at` m along the chip: above `height` over the
    whole robot (its radius plus the ball's, either side)."""
    reach = ROBOT_RADIUS + BALL_RADIUS
    if at + reach >= first_touchdown:
        return False
    for s in (at - reach, at, at + reach):
        t = traj.time_at_distance(max(s, 0.0))
        if t is None or float(traj.position(t)[2]) < height:
            return False
    return True


def plan_header_chip(distance: float, params: ChipParams = DEFAULT) -> ChipPlan | None:
    """The chip whose ball comes down through the header height `distance` m away (its first
    flight), with the least speed; None when that is beyond the kicker's reach."""
    best = None
    h = params.header_height - BALL_RADIUS  # above the launch height
    for angle in np.arange(25.0, 70.0, 2.5):
        th = math.radians(angle)
        c, s = math.cos(th), math.sin(th)
        lift = distance * s / c - h
        if lift <= 0.0:
            continue
        v = math.sqrt(GRAVITY * distance * distance / (2.0 * c * c * lift))
        if v > params.max_speed:
            continue
        t = distance / (v * c)
        if t < v * s / GRAVITY:
            continue  # would pass the point still rising
        if best is None or v < best.speed:
            best = ChipPlan(v, float(angle), distance, t, v * c, True)
    return best


def blockers_along(world, a, b, exclude_ids=(), params: ChipParams = DEFAULT) -> list[float]:
    """Distances (m from a) along the line a-b of opponents within `block_distance` of it."""
    a = np.asarray(a, float)[:2]
    b = np.asarray(b, float)[:2]
    d = b - a
    length = float(np.hypot(*d))
    if length < 1e-9:
        return []
    u = d / length
    out = []
    for r in world.theirs:
        if r.robot_id in exclude_ids or not np.all(np.isfinite(r.pos)):
            continue
        rel = r.pos - a
        along = float(rel @ u)
        across = abs(float(rel[0] * u[1] - rel[1] * u[0]))
        if 0.0 < along < length and across < params.block_distance:
            out.append(along)
    return sorted(out)
