"""The ball as the ball-handling skills see it: where it is, whether it sits on a robot's face,
and where it will be (the perception's trajectory, or our own two-phase prediction).

Robot geometry (RobotSpec defaults): the flat front face that carries kicker and dribbler is
0.08 m in front of the centre and about 0.041 m either side of the heading line; a ball touching
it has its centre `TOUCH` = 0.08 + 0.0215 m in front of the robot's centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.perception.trajectory import BallTrajectory
from smallsize.world.state import RobotState, WorldState

__all__ = [
    "BALL_RADIUS",
    "FACE",
    "FACE_HALF_WIDTH",
    "TOUCH",
    "BallPredictor",
    "BallView",
    "ball_view",
    "face_coords",
    "on_face",
    "unit",
]

FACE = 0.08  # m, robot centre to the flat front face
FACE_HALF_WIDTH = 0.041  # m, half the face's width (where the cylinder is cut)
BALL_RADIUS = 0.0215  # m
TOUCH = FACE + BALL_RADIUS  # m, robot centre to the centre of a ball touching the face
ROBOT_RADIUS = 0.09  # m, the rules' robot radius


def unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    n = float(math.hypot(v[0], v[1]))
    return v / n if n > 1e-12 else np.zeros(2)


def heading_vec(a: float) -> np.ndarray:
    return np.array([math.cos(a), math.sin(a)])


def face_coords(robot: RobotState, p) -> tuple[float, float]:
    """(forward, lateral) of point p in the robot's frame (m)."""
    d = np.asarray(p, float)[:2] - robot.pos
    c, s = math.cos(robot.heading), math.sin(robot.heading)
    return float(c * d[0] + s * d[1]), float(-s * d[0] + c * d[1])


def on_face(robot: RobotState, ball_xy, slack: float = 0.02, lateral: float = 0.035) -> bool:
    """True when the ball touches (or nearly touches) the robot's front face."""
    fwd, lat = face_coords(robot, ball_xy)
    return TOUCH - 0.015 < fwd < TOUCH + slack and abs(lat) < lateral


def leaving_face(robot: RobotState, ball, speed: float) -> bool:
    """The ball moves away from the robot's face faster than `speed` (relative, m/s)."""
    if not ball.known:
        return False
    h = heading_vec(robot.heading)
    rel = float((ball.vel - robot.vel) @ h)
    fwd, lat = face_coords(robot, ball.pos)
    return rel > speed and fwd > FACE and abs(lat) < FACE_HALF_WIDTH + BALL_RADIUS


def guarded_kick(robot: RobotState, ball, kick_speed: float) -> float:
    """`kick_speed`, or 0 when the ball is already leaving the face as fast as a kick sends
    it: arming again would kick it a second time while it is still in the kicker's reach
    (a ball that merely bounced off the face leaves slower and still gets its kick)."""
    if kick_speed <= 0.0:
        return 0.0
    return 0.0 if leaving_face(robot, ball, max(1.0, 0.6 * kick_speed)) else kick_speed


@dataclass(frozen=True)
class BallView:
    """This frame's ball, in the team frame. `known` False: we have no usable position."""

    known: bool
    pos: np.ndarray  # (2,) m (last known when unseen)
    vel: np.ndarray  # (2,) m/s
    z: float  # m, ball centre height
    vz: float
    visible: bool
    chipped: bool

    @property
    def speed(self) -> float:
        return float(math.hypot(self.vel[0], self.vel[1]))

    @property
    def airborne(self) -> bool:
        return self.chipped or self.z > BALL_RADIUS + 0.01


def ball_view(world: WorldState, last: BallView | None = None) -> BallView:
    """The ball from the world state; non-finite values fall back to `last` (or unknown)."""
    b = world.ball
    pos = np.asarray(b.pos, dtype=float).reshape(-1)
    vel = np.asarray(b.vel, dtype=float).reshape(-1)
    if pos.size < 2 or not np.all(np.isfinite(pos[:2])):
        if last is not None and last.known:
            return BallView(True, last.pos, np.zeros(2), BALL_RADIUS, 0.0, False, False)
        return BallView(False, np.zeros(2), np.zeros(2), BALL_RADIUS, 0.0, False, False)
    v2 = vel[:2] if vel.size >= 2 and np.all(np.isfinite(vel[:2])) else np.zeros(2)
    z = float(pos[2]) if pos.size > 2 and math.isfinite(pos[2]) else BALL_RADIUS
    vz = float(vel[2]) if vel.size > 2 and math.isfinite(vel[2]) else 0.0
    return BallView(True, pos[:2].copy(), v2.copy(), z, vz, bool(b.visible), bool(b.chipped))


@dataclass(frozen=True)
class PredictorParams:
    # A speed jump larger than this between frames is a kick (m/s): the slide phase restarts.
    kick_jump: float = 0.5
    # Below this the ball counts as lying still (m/s): vision noise on a resting ball.
    still_speed: float = 0.05


class BallPredictor:
    """Where the ball will be. Uses `world.ball_trajectory` when perception provides one; else
    builds a trajectory from the declared ball model (field.ball_model, field.chip_model),
    remembering the last kick so a freshly kicked ball is known to slide first.
    """

    def __init__(self, params: PredictorParams | None = None) -> None:
        self.params = params or PredictorParams()
        self._last_speed = 0.0
        self._v_switch: float | None = None
        self._hops = 0
        self._last_vz = 0.0
        self._last_t: float | None = None
        self._prev_t: float | None = None
        self._rolling_frames = 0
        self._cache: tuple[float, BallTrajectory] | None = None

    def observe(self, world: WorldState, ball: BallView) -> None:
        """Call once per frame (before `trajectory`)."""
        if self._last_t is not None and world.t == self._last_t:
            return
        self._prev_t, self._last_t = self._last_t, world.t
        self._cache = None
        speed = ball.speed
        model = world.field.ball_model
        dt = world.t - self._prev_t if self._prev_t is not None else 0.0
        if speed - self._last_speed > self.params.kick_jump:
            self._v_switch = model.k_switch * speed  # a kick: slides down to this speed
            self._hops = 0
            self._rolling_frames = 0
        elif self._v_switch is not None and dt > 0.0 and speed > 0.1:
            # A kicked ball that already decelerates like a rolling one is rolling (a ball
            # leaving a spinning dribbler gets rolling spin and never slides).
            decel = (self._last_speed - speed) / dt
            roll = abs(model.acc_roll)
            slide = abs(model.acc_slide)
            self._rolling_frames = self._rolling_frames + 1 if decel < 0.5 * (roll + slide) else 0
            if self._rolling_frames >= 2:
                self._v_switch = None
        if ball.airborne and self._last_vz < -0.3 and ball.vz > 0.05:
            self._hops += 1  # a touchdown: the vertical speed turned from down to up
        self._last_speed = speed
        self._last_vz = ball.vz if ball.airborne else 0.0

    def trajectory(self, world: WorldState, ball: BallView) -> BallTrajectory | None:
        if not ball.known:
            return None
        traj = world.ball_trajectory
        if traj is not None and hasattr(traj, "position"):
            return traj
        if self._cache is not None and self._cache[0] == world.t:
            return self._cache[1]
        f = world.field
        if ball.airborne and (ball.z > BALL_RADIUS + 0.005 or ball.vz > 0.05):
            pos = np.array([ball.pos[0], ball.pos[1], max(ball.z, BALL_RADIUS)])
            vel = np.array([ball.vel[0], ball.vel[1], ball.vz])
            traj = BallTrajectory.chip(
                world.t, pos, vel, f.ball_model, f.chip_model, hops_done=self._hops
            )
        else:
            sliding = self._v_switch is not None and ball.speed > self._v_switch + 1e-6
            traj = BallTrajectory.flat(
                world.t,
                ball.pos,
                ball.vel,
                f.ball_model,
                sliding=sliding,
                v_switch=self._v_switch if sliding else None,
            )
        self._cache = (world.t, traj)
        return traj


def robots_except(world: WorldState, ours_id: int | None = None) -> np.ndarray:
    """(n, 2) positions of every robot but our robot `ours_id`."""
    pts = [r.pos for r in world.ours if r.robot_id != ours_id and np.all(np.isfinite(r.pos))]
    pts += [r.pos for r in world.theirs if np.all(np.isfinite(r.pos))]
    return np.array(pts, float).reshape(-1, 2)


def nearest_robot(robots, p) -> tuple[RobotState | None, float]:
    best, dist = None, math.inf
    for r in robots:
        if not np.all(np.isfinite(r.pos)):
            continue
        d = float(math.hypot(*(r.pos - np.asarray(p, float)[:2])))
        if d < dist:
            best, dist = r, d
    return best, dist


def touching(robot: RobotState, ball_xy, slack: float = 0.015) -> bool:
    """True when the ball touches any part of the robot (within slack)."""
    d = float(math.hypot(*(np.asarray(ball_xy, float)[:2] - robot.pos)))
    return d < ROBOT_RADIUS + BALL_RADIUS + slack
