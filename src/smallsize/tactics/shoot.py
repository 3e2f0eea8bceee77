"""shoot [aim|noaim|deflect] [chip] [speed=<m/s>]: get the ball and shoot at their goal.

aim (default): aim at the centre of the widest free angle on the goal (evaluation.free_angle)
and kick by the delta-margin rule; noaim: kick as soon as the heading is inside the free angle;
deflect: a ball coming at the robot is redirected at once (one-touch aim), a resting one is shot
as with aim. `chip` chips the shot low enough to stay a legal goal (<= 0.15 m).

Tactic states (`Shoot.TRANSITIONS`):

    KICKING --the ball left toward the goal----------------> SHOT (Succeeded)
    KICKING --the ball left elsewhere----------------------> KICKING (a fresh try)
    KICKING --a ball coming at us, deflect mode------------> DEFLECTING
    DEFLECTING --redirected--------------------------------> SHOT (Succeeded)
    DEFLECTING --missed------------------------------------> KICKING
    SHOT    --the shot is over (stopped, bounced back) in open play --> KICKING
    SHOT    --it was our restart's kick--------------------> AFTER (no double touch)
    AFTER   --someone else touched the ball, or play stopped--> KICKING

Status: BUSY while the robot is at the ball (aiming, striking), SUCCEEDED once the shot is off,
IN_PROGRESS otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import heading_vec
from smallsize.skills.base import make_intent
from smallsize.skills.kick_ball import KickBall, KickBallParams, KickBallState, KickRequest
from smallsize.skills.kicking import KickParams, goal_target, kick_speed_for
from smallsize.skills.play_ball import BallTracker, keyword_option, playable, speed_option
from smallsize.skills.redirect import Redirect, RedirectParams, RedirectState
from smallsize.skills.restart import double_touch_forbidden, keep_away, note_restart_kick
from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext, travel_time
from smallsize.world.state import RobotState

__all__ = ["Shoot", "ShootParams", "build"]


class ShootState(StrEnum):
    KICKING = "kicking"
    DEFLECTING = "deflecting"
    SHOT = "shot"
    AFTER = "after"


S = ShootState


@dataclass(frozen=True)
class ShootParams:
    # A chip shot may not rise above 0.15 m to count as a goal: 3 m/s at 25 deg peaks at 0.1 m.
    chip_speed: float = 3.0
    chip_angle_deg: float = 25.0
    # Half-width (rad) added to a free angle too thin to aim into (a closed goal still gets a
    # try at its best gap rather than no shot at all).
    min_range: float = math.radians(1.0)
    # A kicked ball whose path meets the goal line within this much (m) outside a post counts
    # as a shot toward the goal.
    goal_slack: float = 0.15
    deflect_min_speed: float = 1.0  # m/s, slower incoming balls are stopped and shot instead
    busy_distance: float = 0.35  # m from the ball: a kick is under way
    kick: KickParams = field(default_factory=KickParams)
    kick_ball: KickBallParams = field(default_factory=KickBallParams)
    redirect: RedirectParams = field(default_factory=RedirectParams)


def heading_to_goal(field_, pos, vel, slack: float) -> bool:
    """True when a ball at pos moving with vel crosses their goal line between the posts."""
    if vel[0] <= 0.05:
        return False
    t = (field_.half_length - pos[0]) / vel[0]
    y = pos[1] + vel[1] * t
    return abs(y) <= field_.goal_width / 2 + slack


class Shoot(Tactic):
    name = "shoot"
    is_active = True
    TRANSITIONS = {
        S.KICKING: frozenset({S.SHOT, S.DEFLECTING}),
        S.DEFLECTING: frozenset({S.SHOT, S.KICKING}),
        S.SHOT: frozenset({S.KICKING, S.AFTER}),
        S.AFTER: frozenset({S.KICKING}),
    }

    def __init__(
        self,
        mode: str = "aim",
        chip: bool = False,
        speed: float | None = None,
        params: ShootParams | None = None,
    ) -> None:
        super().__init__()
        if mode not in ("aim", "noaim", "deflect"):
            raise ValueError(f"shoot mode must be aim, noaim or deflect, not {mode!r}")
        self.mode, self.chip, self.speed = mode, chip, speed
        self.params = params or ShootParams()
        self.ball = BallTracker()
        self.kicker = KickBall(self.params.kick_ball)
        self.redirect = Redirect(self.params.redirect)
        self.state = S.KICKING
        self.why = "start"
        self.shots = 0

    # ----- state machine -----------------------------------------------------------------

    def go(self, new: ShootState, why: str) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"shoot: {self.state} -> {new} not allowed")
        self.state, self.why = new, why
        if new == S.KICKING:
            self.kicker = KickBall(self.params.kick_ball)
        if new == S.DEFLECTING:
            self.redirect = Redirect(self.params.redirect)

    def _incoming(self, robot: RobotState, ball) -> bool:
        to_robot = robot.pos - ball.pos
        d = float(np.hypot(*to_robot))
        if ball.speed < self.params.deflect_min_speed or d < 0.3:
            return False
        return float(to_robot @ ball.vel) / (d * ball.speed) > math.cos(math.radians(25))

    def _decide(self, ctx: TacticContext, robot: RobotState, ball) -> None:
        p = self.params
        if self.state == S.KICKING:
            if self.kicker.kicked:
                toward = heading_to_goal(ctx.field, ball.pos, ball.vel, p.goal_slack)
                if self.kicker.restart_kick:
                    note_restart_kick(ctx, robot.robot_id, ball.pos)
                if toward or self.kicker.restart_kick:
                    self.shots += 1
                    self.go(S.SHOT, "shot toward the goal" if toward else "restart kick")
                else:
                    self.state, self.why = S.KICKING, "kick missed the goal: again"
                    self.kicker = KickBall(p.kick_ball)
            elif self.mode == "deflect" and self._incoming(robot, ball):
                self.go(S.DEFLECTING, "ball coming at us")
        elif self.state == S.DEFLECTING:
            if self.redirect.state == RedirectState.DONE:
                self.shots += 1
                self.go(S.SHOT, "deflected")
            elif self.redirect.state == RedirectState.MISSED:
                self.go(S.KICKING, "deflection missed")
        elif self.state == S.SHOT:
            if double_touch_forbidden(ctx, robot.robot_id, ball):
                self.go(S.AFTER, "restart kick: no second touch")
            elif (
                not heading_to_goal(ctx.field, ball.pos, ball.vel, p.goal_slack) or ball.speed < 0.3
            ):
                self.go(S.KICKING, "shot over")
        elif self.state == S.AFTER and not double_touch_forbidden(ctx, robot.robot_id, ball):
            self.go(S.KICKING, "someone else touched the ball")

    # ----- the frame ---------------------------------------------------------------------

    def request(self, ctx: TacticContext, robot: RobotState, ball) -> KickRequest:
        p = self.params
        gt = goal_target(ctx.world, ball.pos, exclude_id=robot.robot_id, params=p.kick)
        lo, hi = gt.lo, gt.hi
        if hi - lo < 2 * p.min_range:
            c = gt.center
            lo, hi = c - p.min_range, c + p.min_range
        if self.chip:
            return KickRequest(lo, hi, p.chip_speed, p.chip_angle_deg, self._rule())
        speed = self.speed if self.speed is not None else p.kick.shot_speed
        return KickRequest(lo, hi, kick_speed_for(speed, robot, p.kick), 0.0, self._rule())

    def _rule(self) -> str:
        return "now" if self.mode == "noaim" else "delta"

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        ball = self.ball.update(ctx.world)
        traj = self.ball.trajectory(ctx.world)
        self._decide(ctx, robot, ball)
        ok, why_not = playable(ctx, robot.robot_id, ball)
        self.debug = {"state": str(self.state), "why": self.why, "shots": self.shots}
        if self.state == S.AFTER:
            self._status = Status.SUCCEEDED
            return keep_away(ctx, robot, ball)
        if self.state == S.SHOT:
            self._status = Status.SUCCEEDED
            if ball.known:
                face = math.atan2(*(ball.pos - robot.pos)[::-1])
                return make_intent(robot.pos, face, fallback=robot.pos, label="shoot: shot")
            return make_intent(robot.pos, robot.heading, fallback=robot.pos, label="shoot: shot")
        if self.state == S.DEFLECTING:
            self._status = Status.BUSY

            def target(point):
                return goal_target(ctx.world, point, exclude_id=robot.robot_id).point

            out = self.redirect.step(ctx, robot, ball, traj, target, label="shoot: deflect")
            self.debug["redirect"] = self.redirect.describe()
            return out
        req = self.request(ctx, robot, ball) if ball.known else KickRequest(0.0, 0.0, 0.0)
        out = self.kicker.step(ctx, robot, ball, traj, req, reachable=ok, label="shoot")
        self.debug["kick"] = self.kicker.describe()
        if why_not:
            self.debug["waiting"] = why_not
        at_ball = self.kicker.state in (KickBallState.AIM, KickBallState.STRIKE) or (
            self.kicker.near_ball(robot, ball, self.params.busy_distance) and ok
        )
        self._status = Status.BUSY if at_ball else Status.IN_PROGRESS
        return out

    def target(self, ctx: TacticContext) -> np.ndarray:
        ball = np.asarray(ctx.world.ball.pos, float)[:2]
        if not np.all(np.isfinite(ball)):
            return np.zeros(2)
        goal = ctx.field.their_goal_center
        u = goal - ball
        n = float(np.hypot(*u))
        return ball - (u / n if n > 1e-9 else heading_vec(0.0)) * 0.2

    def estimated_time(self, ctx: TacticContext, robot: RobotState) -> float:
        t = self.target(ctx)
        return travel_time(robot, t, math.atan2(*(ctx.field.their_goal_center - t)[::-1]))


def build(call: TacticCall) -> Shoot:
    return Shoot(
        mode=keyword_option(call, "mode", "aim"),
        chip=call.has_flag("chip"),
        speed=speed_option(call),
    )
