"""position_for_penalty: take the legal place for a penalty kick.

- Our penalty: this robot is the kicker. It stands behind the ball on the line from their goal
  centre through the ball, `kicker_gap` short of touching it, facing the goal (the rules let one
  attacker approach the ball but not touch it before NORMAL_START). Succeeded at NORMAL_START
  (the game state's PENALTY phase, or the ball in play): the play's next step shoots.
- Their penalty: the robot nearest the mark (role assignment's choice) waits for the rebound as
  near as the rules allow, `PENALTY_DISTANCE` plus a margin behind the ball on their kicker's
  side, `rebound_offset` to the side of the kicker's run-up so the way to the ball is open:
  toward the middle of the field, or, for a ball on the mark's line (y = 0), the side the
  robot comes from. The side is chosen once per ball spot (vision noise around y = 0 must not
  flip the target across the kicker's line every frame).
Outside a penalty the side is the one last seen (ours by default).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import (
    PENALTY_DISTANCE,
    ZONE_MARGIN,
    PositioningTactic,
    ball_xy,
    facing,
    legalize,
    robot_radius,
    unit,
)
from smallsize.tactics.base import Intent, Status, TacticContext
from smallsize.world.game_state import Phase
from smallsize.world.state import RobotState

__all__ = ["PositionForPenalty", "PositionForPenaltyParams", "build"]


@dataclass(frozen=True)
class PositionForPenaltyParams:
    kicker_gap: float = 0.08  # m between our kicker's front and the ball: close, never touching
    rebound_offset: float = 0.35  # m sideways from the ball's line at their penalty: a clear run
    centre_band: float = 0.1  # m: a ball this close to y = 0 has no "middle of the field" side


class PositionForPenalty(PositioningTactic):
    name = "position_for_penalty"
    label = "position for penalty"
    is_active = True

    def __init__(self, params: PositionForPenaltyParams | None = None) -> None:
        super().__init__()
        self.params = params or PositionForPenaltyParams()
        self.ours = True  # whose penalty, as last seen in the game state
        # Their penalty: the rebound side (+1 / -1; 0 until chosen) and the ball spot it was
        # chosen for. Kept while the ball stays there: vision noise must not flip it.
        self._side = 0.0
        self._side_ball: np.ndarray | None = None

    def _see_side(self, ctx: TacticContext) -> None:
        g = ctx.game
        if g.phase in (Phase.PENALTY_PREPARE, Phase.PENALTY) and g.ours is not None:
            self.ours = bool(g.ours)
        elif g.phase is Phase.STOP and g.next_phase is Phase.PENALTY_PREPARE:
            self.ours = bool(g.next_ours)

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        f = ctx.world.field
        ball = ball_xy(ctx.world)
        r = robot_radius(f)
        if self.ours:
            d = unit(f.their_goal_center - ball)
            if not np.any(d):
                d = np.array([1.0, 0.0])
            return ball - d * (r + f.ball_radius + self.params.kicker_gap)
        x = ball[0] + PENALTY_DISTANCE + r + 2 * ZONE_MARGIN
        side = self._rebound_side(ball, robot)
        return np.array([x, ball[1] + side * self.params.rebound_offset])

    def _rebound_side(self, ball: np.ndarray, robot: RobotState | None) -> float:
        """+1 / -1: the rebounder's side of the ball's line, chosen once per ball spot."""
        if self._side_ball is not None and float(np.hypot(*(ball - self._side_ball))) > 0.3:
            self._side, self._side_ball = 0.0, None  # the ball was put elsewhere: choose again
        if self._side == 0.0:
            if abs(ball[1]) > self.params.centre_band:
                side = 1.0 if ball[1] < 0 else -1.0  # toward the middle of the field
            elif robot is not None:
                # The ball on the mark's line (y = 0): the side the robot comes from, so its
                # way there stays clear of the ball.
                side = 1.0 if robot.pos[1] >= ball[1] else -1.0
            else:
                return 1.0  # role assignment's estimate, before any robot holds the role
            self._side, self._side_ball = side, ball.copy()
        return self._side

    def place(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        # Our kicker is exempt from the penalty line; the rebounder is not.
        return legalize(ctx, self.choose(ctx, robot), kicker=self.ours, robot=robot)

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        self._see_side(ctx)
        intent = super().step(ctx, robot)
        g = ctx.game
        if self.ours and (g.phase is Phase.PENALTY or g.ball_in_play or g.phase is Phase.RUNNING):
            self._status = Status.SUCCEEDED  # NORMAL_START: the shot is the next step's job
        if self.ours:
            heading = facing(intent.pos, ctx.world.field.their_goal_center)
            return Intent(intent.pos, heading=heading, avoid_ball=True, label="penalty kicker")
        return intent


def build(call: TacticCall) -> PositionForPenalty:
    return PositionForPenalty()
