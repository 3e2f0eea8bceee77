"""Get the ball and kick it at a target: the skill under shoot, pass, chip_pass and clear.

Two ways to kick, chosen by the game state:

- Open play: take the ball onto the dribbler (`Approach` for a resting ball, `Intercept` for a
  moving one), then turn with it and kick by the delta-margin rule (`AimKick`).
- Our restart (free kick, kick-off): the kicker may touch the ball once only (double touch,
  ssl-rules.md §3), so it lines up behind the ball without the dribbler and arms the kicker for
  the final touch: the first contact is the kick.

States and transitions (`KickBall.TRANSITIONS`):

    GET     --ball on the face----------------------------------> AIM
    AIM     --ball off the face---------------------------------> GET
    LINE_UP --lined up close behind the ball, aimed inside------> STRIKE
    STRIKE  --left the line (or no longer aimed)----------------> LINE_UP
    AIM, STRIKE --the ball leaves fast along the heading---------> KICKED
    GET, AIM, LINE_UP, STRIKE --ball unknown or unreachable-----> HOLD
    HOLD    --reachable again-----------------------------------> GET or LINE_UP
    GET <-> LINE_UP: the restart began or the ball came into play without our kick
    LINE_UP, STRIKE --the ball came into play off our face----------> KICKED (the one touch)

`KICKED` is final; the tactic decides what the robot does next.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from smallsize.geom import normalize_angle
from smallsize.skills.aim_kick import AimKick, AimKickParams, AimKickState
from smallsize.skills.approach import Approach, ApproachParams, ApproachState
from smallsize.skills.ball import TOUCH, BallView, face_coords, guarded_kick, heading_vec, on_face
from smallsize.skills.base import Skill, make_intent
from smallsize.skills.delta_margin import margin
from smallsize.skills.intercept import Intercept, InterceptParams, InterceptState
from smallsize.skills.legal import is_goalie, legal_point, rule_speed, waiting_spot
from smallsize.skills.restart import double_touch_forbidden, keep_away
from smallsize.tactics.base import Intent
from smallsize.world.game_state import Phase
from smallsize.world.state import RobotState

__all__ = ["KickBall", "KickBallParams", "KickBallState", "KickRequest", "our_restart"]


class KickBallState(StrEnum):
    GET = "get"
    AIM = "aim"
    LINE_UP = "line_up"
    STRIKE = "strike"
    KICKED = "kicked"
    HOLD = "hold"


S = KickBallState


@dataclass(frozen=True)
class KickRequest:
    """What to kick at this frame (from the tactic)."""

    lo: float  # rad, absolute: the target range [lo, hi] seen from the ball
    hi: float
    kick_speed: float  # m/s, kicker setting (already allowing for the robot's speed)
    kick_angle_deg: float = 0.0  # > 0 chips
    mode: str = "delta"  # "delta": the delta-margin rule; "now": as soon as aimed inside
    may_kick: bool = True  # False: get ready but do not kick yet (a pass waiting for ready)

    @property
    def aim(self) -> float:
        return 0.5 * (self.lo + self.hi)


@dataclass(frozen=True)
class KickBallParams:
    # Above this speed (m/s) the ball is intercepted on its path rather than approached.
    moving_ball: float = 0.6
    # Restart strike: lined up means the robot centre within this of the aim line (m) ...
    line_tol: float = 0.012
    heading_tol: float = math.radians(2.5)  # ... and its heading this close to the aim
    strike_distance: float = 0.17  # m, robot centre to ball centre to start the strike
    strike_speed: float = 0.5  # m/s, driving onto the ball with the kicker armed
    kicked_speed: float = 1.0  # m/s the ball leaves with when the kick fired
    approach: ApproachParams = field(default_factory=ApproachParams)
    # The ball is met as early as possible: whoever gets there first has it.
    intercept: InterceptParams = field(default_factory=lambda: InterceptParams(earliest=True))
    aim: AimKickParams = field(default_factory=AimKickParams)


def our_restart(game) -> bool:
    """Our free kick or kick-off before the ball is in play: one touch only."""
    if game is None:
        return False
    return bool(game.ours) and game.phase in (Phase.FREE_KICK, Phase.KICKOFF)


class KickBall(Skill):
    name = "kick_ball"
    INITIAL = S.GET
    TRANSITIONS = {
        S.GET: frozenset({S.AIM, S.HOLD, S.LINE_UP, S.KICKED}),
        S.AIM: frozenset({S.GET, S.KICKED, S.HOLD}),
        S.LINE_UP: frozenset({S.STRIKE, S.HOLD, S.GET, S.KICKED}),
        S.STRIKE: frozenset({S.KICKED, S.LINE_UP, S.HOLD, S.GET}),
        S.HOLD: frozenset({S.GET, S.LINE_UP}),
        S.KICKED: frozenset(),
    }

    def __init__(self, params: KickBallParams | None = None) -> None:
        super().__init__()
        self.params = params or KickBallParams()
        self.approach = Approach(self.params.approach)
        self.intercept = Intercept(self.params.intercept)
        self.aimer = AimKick(self.params.aim)
        self.kicked_at: float | None = None
        self.kick_speed_seen = 0.0
        self.restart_kick = False  # the kick was a restart's (double-touch rules apply)
        self._using_intercept = False
        # This restart saw us strike at the ball: if it comes into play, that was our touch.
        self._struck = False

    @property
    def kicked(self) -> bool:
        return self.state == S.KICKED

    def near_ball(self, robot: RobotState, ball: BallView, dist: float = 0.35) -> bool:
        return ball.known and float(np.hypot(*(ball.pos - robot.pos))) < dist

    def _ball_left(self, robot: RobotState, ball: BallView) -> bool:
        away = float((ball.vel - robot.vel) @ heading_vec(robot.heading))
        fwd, lat = face_coords(robot, ball.pos)
        return away > self.params.kicked_speed and fwd > TOUCH + 0.005 and abs(lat) < 0.1

    def _lined_up(
        self, robot: RobotState, ball: BallView, req: KickRequest, slack: float = 1.0
    ) -> bool:
        """Close behind the ball on the aim line; `slack` widens the tolerances (a strike
        under way is not broken off for a small drift: each break-off touches the ball)."""
        p = self.params
        u = heading_vec(req.aim)
        rel = robot.pos - ball.pos
        along = float(rel @ u)
        across = abs(float(rel[0] * u[1] - rel[1] * u[0]))
        return (
            -p.strike_distance * slack <= along <= -(TOUCH - 0.02)
            and across < p.line_tol * 2.5 * slack
            and abs(normalize_angle(robot.heading - req.aim)) < p.heading_tol * 2.0 * slack
        )

    def _decide(
        self, ctx, robot, ball: BallView, req: KickRequest, reachable: bool, restart: bool
    ) -> None:
        t = ctx.t
        if self.state == S.KICKED:
            return
        if self.state in (S.AIM, S.STRIKE) and ball.known and self._ball_left(robot, ball):
            self._mark_kicked(t, ball, restart)  # first: the kick may end the restart
            return
        if not ball.known or not reachable:
            self.go(S.HOLD, "ball unknown" if not ball.known else "ball not reachable", t)
            return
        if self.state == S.HOLD:
            self.go(S.LINE_UP if restart else S.GET, "ball reachable", t)
        if restart and self.state in (S.GET, S.AIM):
            if self.state == S.AIM:
                self.go(S.GET, "restart: no dribbling", t)
            self.go(S.LINE_UP, "our restart: one touch only", t)
        elif not restart and self.state in (S.LINE_UP, S.STRIKE):
            in_play = ctx.game is not None and ctx.game.phase is Phase.RUNNING
            near = ball.known and float(np.hypot(*(ball.pos - robot.pos))) < TOUCH + 0.04
            if in_play and (near or self._struck):
                # Our touch put the ball in play (a weak kick or a push): that was the
                # restart's one touch, so no second one now.
                self._mark_kicked(t, ball, True)
                return
            self.go(S.GET, "ball in play", t)
        if self.state == S.GET:
            if on_face(robot, ball.pos) and ball.speed < 1.0:
                self.aimer.reset(t, "new aim")
                self.go(S.AIM, "ball on the face", t)
        elif self.state == S.AIM:
            if self.aimer.state == AimKickState.KICKED or self._ball_left(robot, ball):
                self._mark_kicked(t, ball, restart)
            elif self.aimer.state == AimKickState.LOST:
                self.go(S.GET, "ball lost while aiming", t)
        elif self.state == S.LINE_UP:
            u = heading_vec(req.aim)
            close = float((ball.pos - robot.pos) @ u) < self.params.strike_distance
            aimed = (
                margin(robot.heading, req.lo, req.hi) >= 0.0
                or abs(normalize_angle(robot.heading - req.aim)) < self.params.heading_tol
            )
            if req.may_kick and self._lined_up(robot, ball, req) and close and aimed:
                self._struck = True
                self.go(S.STRIKE, "lined up behind the ball", t)
        elif self.state == S.STRIKE:
            if self._ball_left(robot, ball):
                self._mark_kicked(t, ball, restart)
            elif not self._lined_up(robot, ball, req, slack=2.0):
                # Once striking, the kick is committed: backing off for a receiver that is not
                # ready after all pushes the ball half-struck (in play without a kick).
                self.go(S.LINE_UP, "off the line", t)

    def _mark_kicked(self, t: float, ball: BallView, restart: bool) -> None:
        self.kicked_at = t
        self.kick_speed_seen = ball.speed
        # The game state turns to running as soon as the ball moved, which may be before we
        # see the kick: a strike is always a restart's kick.
        self.restart_kick = restart or self.state in (S.STRIKE, S.LINE_UP)
        self.go(S.KICKED, f"kicked at {ball.speed:.1f} m/s", t)

    def step(
        self,
        ctx,
        robot: RobotState,
        ball: BallView,
        traj,
        req: KickRequest,
        *,
        reachable: bool = True,
        allow_own_area: bool = False,
        label: str = "kick",
    ) -> Intent:
        restart = our_restart(ctx.game)
        allow_own_area = allow_own_area or is_goalie(ctx, robot.robot_id)
        if self.state != S.KICKED and double_touch_forbidden(ctx, robot.robot_id, ball):
            # This robot took our restart (perhaps in another role a moment ago) and nobody
            # else has touched the ball since: a second touch is a foul.
            self.debug = {"state": str(self.state), "why": "no double touch"}
            return keep_away(ctx, robot, ball, label=f"{label}: no double touch")
        self._decide(ctx, robot, ball, req, reachable, restart)
        self.debug = {"state": str(self.state), "why": self.why}
        p = self.params
        common = dict(fallback=robot.pos, allow_own_defense_area=allow_own_area)
        if self.state == S.KICKED:
            # Stand still and let the ball go; the tactic takes over.
            return make_intent(robot.pos, robot.heading, label=f"{label}: kicked", **common)
        if self.state == S.HOLD:
            spot = robot.pos
            if ball.known:
                spot = waiting_spot(
                    ctx,
                    robot.robot_id,
                    ball.pos,
                    -heading_vec(req.aim),
                    allow_own_area=allow_own_area,
                )
            face = math.atan2(*(ball.pos - spot)[::-1]) if ball.known else robot.heading
            return make_intent(
                spot,
                face,
                avoid_ball=True,
                max_speed=rule_speed(ctx.game),
                label=f"{label}: hold",
                **common,
            )
        if self.state == S.AIM:
            out = self.aimer.step(
                ctx,
                robot,
                ball,
                req.lo,
                req.hi,
                kick_speed=req.kick_speed,
                kick_angle_deg=req.kick_angle_deg,
                mode=req.mode,
                may_kick=req.may_kick,
                allow_own_area=allow_own_area,
                label=label,
            )
            self.debug["aim"] = self.aimer.describe()
            return out
        if self.state in (S.LINE_UP, S.STRIKE):
            u = heading_vec(req.aim)
            if self.state == S.STRIKE:
                target = ball.pos - u * (TOUCH - 0.015)
                target = legal_point(ctx, robot.robot_id, target, allow_own_area=allow_own_area)
                return make_intent(
                    target,
                    req.aim,
                    kick_speed=guarded_kick(robot, ball, req.kick_speed),
                    kick_angle_deg=req.kick_angle_deg,
                    max_speed=p.strike_speed,
                    priority=3,
                    label=f"{label}: strike",
                    **common,
                )
            # Line up: the approach's behind point, then creep to the strike distance.
            rel = robot.pos - ball.pos
            behind_ok = float(rel @ -u) > 0.1 and abs(float(rel[0] * u[1] - rel[1] * u[0])) < 0.06
            dist = p.strike_distance - 0.02 if behind_ok else p.approach.behind
            target = legal_point(
                ctx, robot.robot_id, ball.pos - u * dist, allow_own_area=allow_own_area
            )
            return make_intent(
                target,
                req.aim,
                avoid_ball=True,
                max_speed=0.6 if behind_ok else None,
                priority=2,
                label=f"{label}: line up",
                **common,
            )
        # GET: a moving ball is intercepted, a resting one approached.
        moving = ball.speed > (p.moving_ball * (0.7 if self._using_intercept else 1.0))
        if moving != self._using_intercept:
            self._using_intercept = moving
            self.intercept.reset(ctx.t, "new ball")
            self.approach.reset(ctx.t, "new ball")
        if moving:
            out = self.intercept.step(
                ctx, robot, ball, traj, allow_own_area=allow_own_area, label=f"{label}: get"
            )
            self.debug["get"] = self.intercept.describe()
            if self.intercept.state == InterceptState.MISSED:
                self.debug["get_missed"] = True
            return out
        out = self.approach.step(
            ctx, robot, ball, req.aim, allow_own_area=allow_own_area, label=f"{label}: get"
        )
        self.debug["get"] = self.approach.describe()
        if self.approach.state == ApproachState.BLOCKED:
            self.debug["get_blocked"] = True
        return out
