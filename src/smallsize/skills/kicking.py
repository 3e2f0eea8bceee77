"""Kick arithmetic shared by the ball-handling skills: where to aim on their goal, how hard to
kick (within the 6.5 m/s rule), how fast to pass for a given arrival speed, and how to chip.

All speeds are m/s, distances m, angles rad, team frame (their goal at +x).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.evaluation.free_angle import FreeAngle, aim_point, free_angle, widest_interval
from smallsize.geom import FieldGeometry
from smallsize.geom.field import BallModel
from smallsize.perception.trajectory import GRAVITY, BallTrajectory
from smallsize.skills.ball import BALL_RADIUS, ROBOT_RADIUS
from smallsize.world.state import RobotState, WorldState

__all__ = [
    "GoalTarget",
    "KickParams",
    "flat_kick_for_arrival",
    "goal_target",
    "kick_speed_for",
]


@dataclass(frozen=True)
class KickParams:
    # Ball speed a shot aims for (m/s): under the 6.5 m/s rule with room for the robot's motion
    # and the kicker's spread.
    shot_speed: float = 6.0
    # Largest ball speed any kick may produce by our own estimate (m/s): the rule is 6.5.
    max_ball_speed: float = 6.2
    # Ball speed gained per m/s of robot speed toward the ball at the kick (measured in the
    # simulator: a 5 m/s kick from a robot moving at 0.5 / 1.0 m/s left at 5.6 / 6.3 m/s).
    robot_speed_gain: float = 1.4
    # Weakest kick worth arming (m/s): below it the ball barely leaves the face.
    min_kick: float = 0.8
    # Posts are shrunk by this much (m) beyond the ball radius, so an aim at the edge of the
    # free angle still goes in.
    post_margin: float = 0.03
    # Opponents move while a shot is on its way: each one blocks a circle grown by how far it
    # gets sideways before the ball passes it, reach_speed x (distance / shot_speed - reaction)
    # (a goalie saved shots 0.25 m beside it from 1.4 m away in the simulator: ~1 m/s).
    reach_speed: float = 0.8  # m/s
    reaction: float = 0.05  # s before an opponent starts to move
    # Narrowest gap goal_target aims at (rad): where the grown opponents leave less, their
    # reach is scaled down until this much is open, so the target shrinks smoothly toward a
    # closing gap instead of jumping to the widest gap past where they stand (2 <-> 6.7 deg
    # frame to frame at the post made the delta-margin rule fire there).
    min_window: float = math.radians(1.0)


DEFAULT = KickParams()


def kick_speed_for(
    ball_speed: float, robot: RobotState | None, params: KickParams = DEFAULT
) -> float:
    """The kicker setting that gives a resting ball `ball_speed`, allowing for the robot's own
    speed along its heading (the face pushes the ball before the kicker fires)."""
    ball_speed = min(max(ball_speed, 0.0), params.max_ball_speed)
    v_fwd = 0.0
    if robot is not None and np.all(np.isfinite(robot.vel)):
        v_fwd = max(
            0.0,
            float(robot.vel[0] * math.cos(robot.heading) + robot.vel[1] * math.sin(robot.heading)),
        )
    return max(params.min_kick, ball_speed - params.robot_speed_gain * v_fwd)


@dataclass(frozen=True)
class GoalTarget:
    """The widest free angle on their goal seen from a point."""

    lo: float  # rad
    hi: float  # rad
    point: np.ndarray  # (2,) where the centre of the free angle meets the goal line

    @property
    def width(self) -> float:
        return self.hi - self.lo

    @property
    def center(self) -> float:
        return 0.5 * (self.lo + self.hi)


def goal_posts(f: FieldGeometry, ours: bool = False, params: KickParams = DEFAULT):
    a, b = f.goal_posts(ours)
    shrink = BALL_RADIUS + params.post_margin
    return a + np.array([0.0, shrink]), b - np.array([0.0, shrink])


def _shot_obstacles(world, p, exclude_id, params, extra_exclude):
    """(obstacle centres, their radii, how far each gets before a shot from p passes it,
    whether any is theirs)."""
    skip = {exclude_id, *extra_exclude}
    ours = [r.pos for r in world.ours if r.robot_id not in skip and np.all(np.isfinite(r.pos))]
    theirs = [r.pos for r in world.theirs if np.all(np.isfinite(r.pos))]
    obs = np.array(ours + theirs, float).reshape(-1, 2)
    radius = np.full(len(obs), ROBOT_RADIUS + BALL_RADIUS)
    reach = np.zeros(len(obs))
    if theirs:
        d = np.hypot(*(obs[len(ours) :] - p).T)
        reach[len(ours) :] = params.reach_speed * np.maximum(
            d / params.shot_speed - params.reaction, 0.0
        )
    return obs, radius, reach, bool(theirs)


def _shot_window(world, p, a, b, exclude_id, params, extra_exclude):
    """(free angle past opponents grown by how far they get before the shot arrives, the
    obstacle centres, the opponents' centres)."""
    obs, radius, reach, theirs = _shot_obstacles(world, p, exclude_id, params, extra_exclude)
    return free_angle(p, a, b, obs, radius + reach, facing=(-1.0, 0.0)), obs, theirs


def shot_window(
    world: WorldState, from_xy, exclude_id: int | None = None, params: KickParams = DEFAULT
) -> float:
    """Width (rad) of the widest gap on their goal that no opponent can close before a shot
    from `from_xy` arrives (0 when every gap can be closed): the chance a shot really has."""
    a, b = goal_posts(world.field, False, params)
    p = np.asarray(from_xy, float)[:2]
    if not np.all(np.isfinite(p)):
        return 0.0
    fa, _, _ = _shot_window(world, p, a, b, exclude_id, params, ())
    return float(fa.width) if fa.width > 0.0 else 0.0


def goal_target(
    world: WorldState,
    from_xy,
    exclude_id: int | None = None,
    params: KickParams = DEFAULT,
    extra_exclude: tuple[int, ...] = (),
) -> GoalTarget:
    """The widest free angle on their goal from `from_xy` past every robot but ours
    `exclude_id` (and `extra_exclude`); robots are circles grown by the ball radius."""
    f = world.field
    a, b = goal_posts(f, False, params)
    p = np.asarray(from_xy, float)[:2]
    obs, radius, reach, theirs = _shot_obstacles(world, p, exclude_id, params, extra_exclude)
    fa = free_angle(p, a, b, obs, radius + reach, facing=(-1.0, 0.0))
    if not fa.width >= params.min_window and theirs:
        # The gaps they can close leave less than min_window: take the widest gap at the
        # largest share of their reach that leaves min_window open (bisection; at worst the
        # gap past where they stand), so the target narrows smoothly as a gap closes.
        # The compiled kernel directly: nine calls cost what one free_angle() call does.
        args = (float(p[0]), float(p[1]), float(a[0]), float(a[1]), float(b[0]), float(b[1]))
        obs = np.ascontiguousarray(obs, float)
        best = FreeAngle(*widest_interval(*args, -1.0, 0.0, obs, radius))
        if best.width >= params.min_window:
            lo, hi = 0.0, 1.0
            for _ in range(8):
                mid = 0.5 * (lo + hi)
                trial = FreeAngle(*widest_interval(*args, -1.0, 0.0, obs, radius + mid * reach))
                if trial.width >= params.min_window:
                    lo, best = mid, trial
                else:
                    hi = mid
        if best.width > fa.width:
            fa = best
    if not fa.width > 0.0:
        centre = 0.5 * (a + b)
        ang = math.atan2(centre[1] - p[1], centre[0] - p[0])
        return GoalTarget(ang, ang, centre)
    return GoalTarget(fa.lo, fa.hi, aim_point(p, fa.center, a, b))


def in_field_speed(
    f: FieldGeometry, from_xy, angle: float, max_speed: float, margin: float = 0.5
) -> float:
    """The flat kick speed (at most max_speed) whose ball stops `margin` m inside the field
    boundary along `angle`, under the declared ball model."""
    u = (math.cos(angle), math.sin(angle))
    limits = [
        (math.copysign(half, u[axis]) - float(from_xy[axis])) / u[axis]
        for axis, half in ((0, f.half_length), (1, f.half_width))
        if abs(u[axis]) > 1e-6
    ]
    room = max(min(limits, default=math.inf) - margin, 0.3)
    return float(min(max_speed, flat_kick_for_arrival(room, 0.0, f.ball_model)))


def lane_clearance(
    world: WorldState, a, b, exclude: tuple[int, ...] = (), theirs_only: bool = False
) -> float:
    """Smallest distance (m) from the segment a-b to a robot centre: theirs, and ours except
    those in `exclude` (none of ours with theirs_only); inf when there is nobody."""
    a = np.asarray(a, float)[:2]
    b = np.asarray(b, float)[:2]
    pts = [r.pos for r in world.theirs]
    if not theirs_only:
        pts += [r.pos for r in world.ours if r.robot_id not in exclude]
    pts = np.array([p for p in pts if np.all(np.isfinite(p))], float).reshape(-1, 2)
    if len(pts) == 0:
        return math.inf
    d = b - a
    dd = float(d @ d)
    t = np.zeros(len(pts)) if dd < 1e-12 else np.clip((pts - a) @ d / dd, 0.0, 1.0)
    closest = a + t[:, None] * d
    return float(np.min(np.hypot(*(closest - pts).T)))


def flat_kick_for_arrival(distance: float, arrival_speed: float, model: BallModel) -> float:
    """Kick speed (m/s) so a flat ball arrives `distance` m away at `arrival_speed` m/s under the
    two-phase model (slides at acc_slide to k_switch of the kick speed, then rolls)."""
    a_s = abs(model.acc_slide)
    a_r = abs(model.acc_roll)
    ks = model.k_switch
    d = max(distance, 0.0)
    va = max(arrival_speed, 0.0)
    # Arrival while still sliding: v0^2 = va^2 + 2 a_s d, valid if the slide lasts past d.
    v0 = math.sqrt(va * va + 2.0 * a_s * d)
    if va >= ks * v0:
        return v0
    # Arrival while rolling: v0^2 (ks^2 + a_r (1 - ks^2) / a_s) = va^2 + 2 a_r d.
    denom = ks * ks + a_r * (1.0 - ks * ks) / max(a_s, 1e-9)
    return math.sqrt((va * va + 2.0 * a_r * d) / denom)


def flat_arrival(distance: float, kick: float, model: BallModel, t0: float = 0.0):
    """(time, speed) at which a flat kick of `kick` m/s reaches `distance`; None if it stops."""
    traj = BallTrajectory.flat(t0, np.zeros(2), np.array([kick, 0.0]), model, sliding=True)
    t = traj.time_at_distance(distance)
    if t is None:
        return None
    return t - t0, float(np.linalg.norm(traj.velocity(t)[:2]))


def height_time(vz: float, z0: float, height: float, descending: bool = True) -> float | None:
    """When a ballistic ball at height z0 moving up at vz reaches `height` (the later crossing
    when descending)."""
    disc = vz * vz - 2.0 * GRAVITY * (height - z0)
    if disc < 0.0:
        return None
    root = math.sqrt(disc)
    t = (vz + root) / GRAVITY if descending else (vz - root) / GRAVITY
    return t if t >= 0.0 else None
