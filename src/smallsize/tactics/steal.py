"""steal: take the ball from the opponent that has it.

While an opponent holds the ball (it sits in front of that robot, within `holding`), our robot
presses on the ball from its open side, facing it with the dribbler spinning and the kicker armed
toward a safe direction, so a ball that comes free is poked away or taken. Once the ball is
loose it goes and takes it onto the dribbler (skills/kick_ball.py, without kicking) and holds it
facing upfield.

Tactic states (`Steal.TRANSITIONS`):

    PRESS --the ball is loose---------------------------> TAKE
    TAKE  --an opponent has it again--------------------> PRESS
    TAKE  --ball on our dribbler------------------------> HAVE (Succeeded)
    HAVE  --ball lost------------------------------------> TAKE or PRESS

Status: IN_PROGRESS while pressing or taking, SUCCEEDED while we hold the ball.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import TOUCH, BallView, face_coords, guarded_kick, unit
from smallsize.skills.base import make_intent
from smallsize.skills.kick_ball import KickBall, KickBallState, KickRequest
from smallsize.skills.kicking import goal_target
from smallsize.skills.legal import legal_point, rule_speed, waiting_spot
from smallsize.skills.play_ball import BallTracker, playable
from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext
from smallsize.world.state import RobotState

__all__ = ["Steal", "StealParams", "build", "holder"]


class StealState(StrEnum):
    PRESS = "press"
    TAKE = "take"
    HAVE = "have"


S = StealState


@dataclass(frozen=True)
class StealParams:
    # An opponent whose face is this close to the ball (m, centre to ball centre) holds it.
    holding: float = 0.14
    poke_speed: float = 3.0  # m/s, kicker armed while pressing: a freed ball is poked away
    dribbler_rpm: float = 3000.0


def holder(world, ball: BallView, holding: float = 0.14) -> RobotState | None:
    """The opponent that has the ball in front of it, or None."""
    if not ball.known:
        return None
    best, dist = None, math.inf
    for r in world.theirs:
        if not np.all(np.isfinite(r.pos)):
            continue
        d = float(np.hypot(*(ball.pos - r.pos)))
        fwd, _ = face_coords(r, ball.pos)
        if d < holding and fwd > 0.04 and d < dist:
            best, dist = r, d
    return best


class Steal(Tactic):
    name = "steal"
    is_active = True
    TRANSITIONS = {
        S.PRESS: frozenset({S.TAKE}),
        S.TAKE: frozenset({S.PRESS, S.HAVE}),
        S.HAVE: frozenset({S.TAKE, S.PRESS}),
    }

    def __init__(self, params: StealParams | None = None) -> None:
        super().__init__()
        self.params = params or StealParams()
        self.ball = BallTracker()
        self.kicker = KickBall()
        self.state = S.PRESS
        self.why = "start"

    def go(self, new: StealState, why: str) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"steal: {self.state} -> {new} not allowed")
        self.state, self.why = new, why
        if new == S.TAKE:
            self.kicker = KickBall()

    def _decide(self, ctx, robot, ball) -> RobotState | None:
        opp = holder(ctx.world, ball, self.params.holding)
        if self.state == S.PRESS and opp is None and ball.known:
            self.go(S.TAKE, "ball loose")
        elif self.state == S.TAKE:
            if opp is not None:
                self.go(S.PRESS, f"opponent {opp.robot_id} has the ball")
            elif self.kicker.state == KickBallState.AIM:
                self.go(S.HAVE, "ball on our dribbler")
        elif self.state == S.HAVE and self.kicker.state != KickBallState.AIM:
            self.go(S.PRESS if opp is not None else S.TAKE, "ball lost")
        return opp

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        p = self.params
        ball = self.ball.update(ctx.world)
        traj = self.ball.trajectory(ctx.world)
        opp = self._decide(ctx, robot, ball)
        ok, why_not = playable(ctx, robot.robot_id, ball)
        self.debug = {
            "state": str(self.state),
            "why": self.why,
            "holder": None if opp is None else opp.robot_id,
        }
        self._status = Status.SUCCEEDED if self.state == S.HAVE else Status.IN_PROGRESS
        if not ball.known:
            return make_intent(robot.pos, robot.heading, fallback=robot.pos, label="steal: no ball")
        if not ok and self.state != S.HAVE:
            # Not ours to play now (a stoppage, their restart, a defense area): wait off it.
            spot = waiting_spot(ctx, robot.robot_id, ball.pos, unit(robot.pos - ball.pos))
            face = math.atan2(*(ball.pos - spot)[::-1])
            return make_intent(
                spot,
                face,
                fallback=robot.pos,
                avoid_ball=True,
                max_speed=rule_speed(ctx.game),
                label=f"steal: wait ({why_not})",
            )
        if self.state == S.PRESS and opp is not None:
            # Press on the ball from its open side (the navigator keeps us off the opponent).
            side = unit(ball.pos - opp.pos)
            target = legal_point(ctx, robot.robot_id, ball.pos + side * (TOUCH - 0.01))
            face = math.atan2(*(ball.pos - target)[::-1])
            poke = guarded_kick(robot, ball, p.poke_speed) if ok else 0.0
            return make_intent(
                target,
                face,
                fallback=robot.pos,
                kick_speed=poke,
                dribbler_rpm=p.dribbler_rpm,
                priority=2,
                label="steal: press",
            )
        gt = goal_target(ctx.world, ball.pos, exclude_id=robot.robot_id)
        req = KickRequest(gt.lo, gt.hi, 0.0, may_kick=False)
        out = self.kicker.step(ctx, robot, ball, traj, req, reachable=ok, label="steal")
        if why_not:
            self.debug["waiting"] = why_not
        return out

    def target(self, ctx: TacticContext) -> np.ndarray:
        ball = np.asarray(ctx.world.ball.pos, float)[:2]
        return ball if np.all(np.isfinite(ball)) else np.zeros(2)


def build(call: TacticCall) -> Steal:
    return Steal()
