"""position_for_kick [target]: the kicker of our restart gets behind the ball, facing where the
kick will go (the target point, default their goal's centre).

It stands `distance` behind the ball on the line from the target through the ball, never
touching the ball (before a kick-off's NORMAL_START the ball may not be touched, and the kick
that follows may touch it only once). Where the rules keep robots off the ball (STOP before the
restart) it stands 0.5 m plus a margin away, and it keeps under the STOP speed limit while one
applies. It Succeeds once the restart is ready (our free kick has been given, or NORMAL_START
after our kick-off prepare) and the robot is in place; when the ball is already in play it
Succeeds at once (the next tactic should go for the ball).

Tactic states (`PositionForKick.TRANSITIONS`):

    MOVING --in place (position, heading, still)------------> IN_PLACE
    IN_PLACE --pushed off the spot / the ball moved----------> MOVING
    IN_PLACE --the restart is ready---------------------------> READY (Succeeded)
    MOVING, IN_PLACE --the ball is in play--------------------> READY (Succeeded)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from smallsize.skills.ball import ROBOT_RADIUS, unit
from smallsize.skills.base import make_intent
from smallsize.skills.legal import ball_keepout, legal_point
from smallsize.skills.play_ball import BallTracker, point_option, resolve_point
from smallsize.strategy.play import Point, TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext, travel_time
from smallsize.world.game_state import STOP_SPEED_LIMIT, Phase
from smallsize.world.state import RobotState

__all__ = ["PositionForKick", "PositionForKickParams", "build"]


class PositionState(StrEnum):
    MOVING = "moving"
    IN_PLACE = "in_place"
    READY = "ready"


S = PositionState


@dataclass(frozen=True)
class PositionForKickParams:
    distance: float = 0.2  # m, ball centre to robot centre behind it (clear of the ball)
    # STOP: the rules' 0.5 m from the robot's edge, plus a margin for tracking error (m).
    stop_distance: float = 0.5 + ROBOT_RADIUS + 0.08
    place_tol: float = 0.05  # m
    heading_tol: float = math.radians(8.0)
    still_speed: float = 0.2  # m/s
    # Kept below a rule speed limit (m/s): the navigator plans under it too, this is our own.
    speed_margin: float = 0.3


class PositionForKick(Tactic):
    name = "position_for_kick"
    is_active = True
    TRANSITIONS = {
        S.MOVING: frozenset({S.IN_PLACE, S.READY}),
        S.IN_PLACE: frozenset({S.MOVING, S.READY}),
        S.READY: frozenset(),
    }

    def __init__(
        self, target: Point | None = None, params: PositionForKickParams | None = None
    ) -> None:
        super().__init__()
        self.target_point = target
        self.params = params or PositionForKickParams()
        self.ball = BallTracker()
        self.state = S.MOVING
        self.why = "start"
        self._spot: np.ndarray | None = None

    def go(self, new: PositionState, why: str) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"position_for_kick: {self.state} -> {new} not allowed")
        self.state, self.why = new, why

    @staticmethod
    def restart_ready(game) -> bool:
        """Our free kick is on, or our kick-off's NORMAL_START came."""
        if game is None:
            return True
        return bool(game.ours) and game.phase in (Phase.FREE_KICK, Phase.KICKOFF)

    def aim_point(self, ctx: TacticContext, ball_xy) -> np.ndarray:
        p = resolve_point(self.target_point, ctx, ball_xy)
        return ctx.field.their_goal_center if p is None else p

    def pose(self, ctx: TacticContext, robot: RobotState, ball_xy) -> tuple[np.ndarray, float]:
        p = self.params
        aim = self.aim_point(ctx, ball_xy)
        u = unit(aim - ball_xy)
        if not np.any(u):
            u = np.array([1.0, 0.0])
        keep = ball_keepout(ctx.game)  # STOP, or (by mistake) their restart
        dist = p.distance if keep <= 0.0 else max(p.stop_distance, keep)
        spot = legal_point(ctx, robot.robot_id, ball_xy - u * dist)
        return spot, math.atan2(u[1], u[0])

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        p = self.params
        ball = self.ball.update(ctx.world)
        game = ctx.game
        self.debug = {"state": str(self.state), "why": self.why}
        if not ball.known:
            self._status = Status.IN_PROGRESS
            return make_intent(
                robot.pos, robot.heading, fallback=robot.pos, label="position_for_kick: no ball"
            )
        spot, heading = self.pose(ctx, robot, ball.pos)
        self._spot = spot
        there = float(np.hypot(*(robot.pos - spot))) < p.place_tol
        facing = abs(math.remainder(robot.heading - heading, 2 * math.pi)) < p.heading_tol
        still = float(np.hypot(*robot.vel)) < p.still_speed
        in_play = game is not None and game.phase is Phase.RUNNING
        if self.state != S.READY:
            if in_play:
                self.go(S.READY, "ball in play: go for it")
            elif self.state == S.MOVING and there and facing and still:
                self.go(S.IN_PLACE, "behind the ball")
            elif self.state == S.IN_PLACE and not (there and facing):
                self.go(S.MOVING, "off the spot")
            if self.state == S.IN_PLACE and self.restart_ready(game):
                self.go(S.READY, "restart ready and in place")
        self._status = Status.SUCCEEDED if self.state == S.READY else Status.IN_PROGRESS
        limit = None if game is None else game.speed_limit
        max_speed = None if limit is None else max(limit - p.speed_margin, 0.1)
        if limit is None and game is not None and game.phase is Phase.STOP:
            max_speed = STOP_SPEED_LIMIT - p.speed_margin
        return make_intent(
            spot,
            heading,
            fallback=robot.pos,
            avoid_ball=True,
            max_speed=max_speed,
            label=f"position_for_kick: {self.state}",
        )

    def target(self, ctx: TacticContext) -> np.ndarray:
        ball = np.asarray(ctx.world.ball.pos, float)[:2]
        if not np.all(np.isfinite(ball)):
            return np.zeros(2)
        aim = self.aim_point(ctx, ball)
        return ball - unit(aim - ball) * self.params.distance

    def estimated_time(self, ctx: TacticContext, robot: RobotState) -> float:
        return travel_time(robot, self.target(ctx))


def build(call: TacticCall) -> PositionForKick:
    return PositionForKick(point_option(call, "target"))
