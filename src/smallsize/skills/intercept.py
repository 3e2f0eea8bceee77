"""Intercept: meet a moving ball on its path, facing it, and take it onto the dribbler.

`plan_intercept` finds where to meet the ball: the point of its predicted path (the perception's
trajectory, or our own two-phase prediction) that the robot can reach first with time to spare,
or, for a robot already near the path, the point of the path nearest to it (the receiver only
steps sideways instead of running at the ball).

States and transitions (`Intercept.TRANSITIONS`):

    MOVE    --at the meeting point--------------------------> WAIT
    WAIT    --the meeting point moved away------------------> MOVE
    MOVE, WAIT --ball on the face, slow relative to us-------> CONTROL
    MOVE, WAIT, MISSED --ball slow and near (bounced off)----> SECURE
    SECURE  --ball on the face--------------------------------> CONTROL
    SECURE  --ball fast again---------------------------------> MOVE
    CONTROL --ball off the face-------------------------------> SECURE
    MOVE, WAIT, SECURE --no reachable point, ball past us----> MISSED
    MISSED  --a reachable point again-------------------------> MOVE

WAIT cushions a fast ball: just before it arrives the robot gives way along the ball's path so
the ball does not bounce off the face. SECURE drives onto a slow ball (an `Approach`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from smallsize.skills.approach import Approach
from smallsize.skills.ball import TOUCH, BallView, face_coords, on_face, unit
from smallsize.skills.base import Skill, make_intent
from smallsize.skills.legal import is_goalie, legal_point
from smallsize.tactics.base import Intent
from smallsize.world.state import RobotState

__all__ = ["Intercept", "InterceptParams", "InterceptPlan", "InterceptState", "plan_intercept"]


class InterceptState(StrEnum):
    MOVE = "move"
    WAIT = "wait"
    CONTROL = "control"
    SECURE = "secure"
    MISSED = "missed"


S = InterceptState


@dataclass(frozen=True)
class InterceptParams:
    # Robot capability for the reach estimate (slower than the real robot: the estimate must
    # not promise what the robot cannot do).
    speed: float = 2.0  # m/s
    accel: float = 3.5  # m/s^2
    turn_rate: float = 4.0  # rad/s
    reaction: float = 0.1  # s, before the robot starts to move
    slack: float = 0.15  # s, the robot should be in place this long before the ball
    horizon: float = 4.0  # s, how far ahead along the path to look
    dt: float = 0.04  # s, sampling of the path
    # A robot this close to the path (m) steps onto it instead of running at the ball.
    sidestep: float = 0.8
    # Go to the earliest reachable point instead (winning the ball beats staying in place).
    earliest: bool = False
    arrive_tol: float = 0.05  # m, at the meeting point
    replan_tol: float = 0.15  # m, the meeting point moved this far: move again
    slow_ball: float = 0.6  # m/s, below this a ball near the robot is simply driven onto
    # A ball near the robot moving away from it slower than this (m/s) is chased from behind.
    chase_speed: float = 1.5
    near_ball: float = 0.6  # m, "near" for SECURE
    control_rel_speed: float = 0.6  # m/s, ball-robot relative speed that counts as controlled
    # Cushion: this close (m) and faster than cushion_min (m/s), the robot gives way (a
    # 1.1 m/s pass met standing still bounced off the face at 0.75 m/s in the simulator).
    cushion_distance: float = 0.3
    cushion_min: float = 0.8
    cushion_fraction: float = 0.35  # of the ball's speed
    dribbler_rpm: float = 3000.0


@dataclass(frozen=True)
class InterceptPlan:
    ball_point: np.ndarray  # (2,) where the ball centre will touch the face
    robot_point: np.ndarray  # (2,) where the robot centre should be
    heading: float  # facing the incoming ball
    t_ball: float  # s (absolute) when the ball gets there
    t_robot: float  # s (relative) the robot needs
    ball_speed: float  # m/s at the meeting point


def reach_time(distance: float, p: InterceptParams) -> float:
    ramp = p.speed * p.speed / p.accel
    if distance < ramp:
        return 2.0 * math.sqrt(max(distance, 0.0) / p.accel)
    return distance / p.speed + p.speed / p.accel


def plan_intercept(
    traj, robot: RobotState, t_now: float, params: InterceptParams, legal=None
) -> InterceptPlan | None:
    """Where to meet the ball, or None when the robot cannot get in front of it in time.

    legal(point) -> point: the legal point nearest to a robot position (points it moves are
    skipped)."""
    p = params
    if traj is None:
        return None
    t_stop = float(getattr(traj, "stop_time", t_now + p.horizon))
    t_end = min(t_now + p.horizon, t_stop)
    if t_end <= t_now + 1e-3:
        return None
    ts = np.arange(t_now + p.dt, t_end, p.dt)
    if ts.size == 0:
        return None
    pos = np.asarray(traj.position(ts))
    vel = np.asarray(traj.velocity(ts))
    xy, vxy = pos[:, :2], vel[:, :2]
    z = pos[:, 2]
    speed = np.hypot(vxy[:, 0], vxy[:, 1])
    moving = speed > 0.05
    low = z < 0.05  # on the ground (a chip's flight goes over the robot)
    vhat = vxy / np.maximum(speed, 1e-9)[:, None]
    robot_pts = xy + TOUCH * vhat
    d = np.hypot(*(robot_pts - robot.pos).T)
    heading = np.arctan2(-vhat[:, 1], -vhat[:, 0])
    turn = np.abs(np.remainder(heading - robot.heading + math.pi, 2 * math.pi) - math.pi)
    ramp = p.speed * p.speed / p.accel
    t_move = np.where(d < ramp, 2.0 * np.sqrt(d / p.accel), d / p.speed + p.speed / p.accel)
    t_need = np.maximum(t_move, turn / p.turn_rate) + p.reaction
    # Already there (and facing the ball): no reaction time and no slack needed.
    there = (d < p.arrive_tol) & (turn < 0.2)
    t_need = np.where(there, 0.0, t_need)
    ok = moving & low & (t_need + np.where(there, 0.0, p.slack) <= ts - t_now)
    if legal is not None:
        for i in np.flatnonzero(ok):
            q = legal(robot_pts[i])
            if math.hypot(*(q - robot_pts[i])) > 0.02:
                ok[i] = False
    if not ok.any():
        return None
    # A robot near the path steps onto it: the feasible point closest to the robot, if it is
    # close; otherwise the earliest feasible point.
    i_near = int(np.argmin(np.where(ok, d, np.inf)))
    i_first = int(np.flatnonzero(ok)[0])
    i = i_near if d[i_near] < p.sidestep and not p.earliest else i_first
    return InterceptPlan(
        ball_point=xy[i].copy(),
        robot_point=robot_pts[i].copy(),
        heading=float(heading[i]),
        t_ball=float(ts[i]),
        t_robot=float(t_need[i]),
        ball_speed=float(speed[i]),
    )


class Intercept(Skill):
    name = "intercept"
    INITIAL = S.MOVE
    TRANSITIONS = {
        S.MOVE: frozenset({S.WAIT, S.CONTROL, S.SECURE, S.MISSED}),
        S.WAIT: frozenset({S.MOVE, S.CONTROL, S.SECURE, S.MISSED}),
        S.SECURE: frozenset({S.CONTROL, S.MOVE, S.MISSED}),
        S.CONTROL: frozenset({S.SECURE, S.MOVE}),
        S.MISSED: frozenset({S.MOVE, S.SECURE}),
    }

    def __init__(self, params: InterceptParams | None = None) -> None:
        super().__init__()
        self.params = params or InterceptParams()
        self.plan: InterceptPlan | None = None
        self.secure = Approach()

    def controlled(self, robot: RobotState, ball: BallView) -> bool:
        rel = float(np.hypot(*(ball.vel - robot.vel)))
        return on_face(robot, ball.pos) and rel < self.params.control_rel_speed

    def _coming(self, robot: RobotState, ball: BallView) -> bool:
        return float((robot.pos - ball.pos) @ ball.vel) > 0.0

    def _chase(self, robot: RobotState, ball: BallView) -> bool:
        """A ball near us moving away slowly: drive after it rather than around it."""
        p = self.params
        near = float(np.hypot(*(ball.pos - robot.pos))) < p.near_ball
        return near and not self._coming(robot, ball) and ball.speed < p.chase_speed

    def _ball_past(self, robot: RobotState, ball: BallView) -> bool:
        """The ball moves away from the robot and is already beside or behind it."""
        to_robot = robot.pos - ball.pos
        return float(to_robot @ ball.vel) < 0.0 and float(np.hypot(*to_robot)) > 0.25

    def _decide(self, ctx, robot: RobotState, ball: BallView, plan) -> None:
        p, t = self.params, ctx.t
        near = float(np.hypot(*(ball.pos - robot.pos))) < p.near_ball
        slow = (ball.speed < p.slow_ball or self._chase(robot, ball)) and not ball.airborne
        if self.state in (S.MOVE, S.WAIT):
            if self.controlled(robot, ball):
                self.go(S.CONTROL, "ball on the face", t)
            elif slow and near and not (plan is not None and self._coming(robot, ball)):
                # A slow ball still rolling onto our face is received, not driven around.
                self.go(S.SECURE, "slow ball nearby", t)
            elif plan is None and (slow or self._ball_past(robot, ball)):
                self.go(S.MISSED, "no reachable point on the ball's path", t)
            elif plan is not None:
                dist = float(np.hypot(*(robot.pos - plan.robot_point)))
                if self.state == S.MOVE and dist < p.arrive_tol:
                    self.go(S.WAIT, "at the meeting point", t)
                elif self.state == S.WAIT and dist > p.replan_tol:
                    self.go(S.MOVE, "meeting point moved", t)
        elif self.state == S.SECURE:
            if self.controlled(robot, ball):
                self.go(S.CONTROL, "ball on the face", t)
            elif not slow and plan is not None:
                self.go(S.MOVE, "ball moving again", t)
            elif not slow and plan is None and self._ball_past(robot, ball):
                self.go(S.MISSED, "ball got away", t)
        elif self.state == S.CONTROL:
            if not on_face(robot, ball.pos):
                self.go(S.MOVE if (not slow and plan is not None) else S.SECURE, "ball lost", t)
        elif self.state == S.MISSED:
            if plan is not None:
                self.go(S.MOVE, "reachable again", t)
            elif slow:
                self.go(S.SECURE, "ball came to rest", t)

    def step(
        self,
        ctx,
        robot: RobotState,
        ball: BallView,
        traj,
        *,
        label="intercept",
        allow_own_area: bool = False,
        dribble: bool = True,
    ) -> Intent:
        p = self.params
        allow_own_area = allow_own_area or is_goalie(ctx, robot.robot_id)

        def legal(q):
            return legal_point(ctx, robot.robot_id, q, allow_own_area=allow_own_area)

        plan = None
        if ball.known and ball.speed >= 0.05:
            plan = plan_intercept(traj, robot, ctx.t, p, legal)
            if (
                plan is None
                and self.state == S.WAIT
                and self.plan is not None
                and (self._coming(robot, ball))
            ):
                plan = self.plan  # the ball is nearly here: stay on the spot
        self.plan = plan
        if not ball.known:
            return make_intent(
                robot.pos, robot.heading, fallback=robot.pos, label=f"{label}: no ball"
            )
        self._decide(ctx, robot, ball, plan)
        rpm = p.dribbler_rpm if dribble else 0.0
        common = dict(fallback=robot.pos, allow_own_defense_area=allow_own_area, priority=2)
        self.debug = {
            "plan": None if plan is None else [round(float(v), 3) for v in plan.ball_point]
        }
        if self.state in (S.SECURE, S.MISSED):
            aim = math.atan2(*(ball.pos - robot.pos)[::-1])
            return self.secure.step(
                ctx,
                robot,
                ball,
                aim,
                dribble=dribble,
                allow_own_area=allow_own_area,
                label=f"{label}: secure",
            )
        if self.state == S.CONTROL:
            hold = legal(
                ball.pos
                - (TOUCH - 0.005) * np.array([math.cos(robot.heading), math.sin(robot.heading)])
            )
            return make_intent(
                hold,
                robot.heading,
                dribbler_rpm=rpm,
                max_speed=0.5,
                label=f"{label}: control",
                **common,
            )
        if plan is None:
            # Nothing reachable yet: stand between the ball and where it is going, facing it.
            face = math.atan2(*(ball.pos - robot.pos)[::-1])
            return make_intent(robot.pos, face, dribbler_rpm=rpm, label=f"{label}: watch", **common)
        target = plan.robot_point
        if self.state == S.WAIT:
            fwd, _ = face_coords(robot, ball.pos)
            incoming = float(ball.vel @ unit(robot.pos - ball.pos))
            if fwd < TOUCH + p.cushion_distance and incoming > p.cushion_min:
                # Give way along the ball's path so it does not bounce off.
                give = unit(ball.vel)
                return make_intent(
                    legal(target + give * 0.2),
                    plan.heading,
                    dribbler_rpm=rpm,
                    max_speed=max(p.cushion_fraction * incoming, 0.1),
                    label=f"{label}: cushion",
                    **common,
                )
        return make_intent(
            target, plan.heading, dribbler_rpm=rpm, label=f"{label}: {self.state}", **common
        )
