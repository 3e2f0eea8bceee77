"""position_for_start <target>: go to the legal spot nearest the target for the current restart.

The target is a play point (``{F -0.15 0.5}``, ``{B -1.3 0.4}`` relative to the ball). What is
legal comes from the game state (`_geometry.rule_zones`, ssl-rules.md section 3): kick-off
(ours or theirs, prepare and until the ball is in play): own half, outside the centre circle;
penalty: 1 m behind the ball on the kicker's side; STOP, their free kick and kick-off: 0.5 m
from the ball; their placement: 0.5 m from the ball-to-target stadium; always inside the field
and outside both defense areas. During STOP it already obeys the restart that follows
(`next_command`), so the robots are in place when it comes.
"""

from __future__ import annotations

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import PositioningTactic, ball_xy, resolve_point
from smallsize.tactics.base import TacticContext
from smallsize.world.state import RobotState

__all__ = ["PositionForStart", "build"]


class PositionForStart(PositioningTactic):
    name = "position_for_start"
    label = "position for start"

    def __init__(self, target) -> None:
        super().__init__()
        self.spot = target  # a play Point, or an (x, y) pair

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        if isinstance(self.spot, tuple | list | np.ndarray):
            return np.asarray(self.spot, float)
        return resolve_point(
            self.spot,
            ball_xy(ctx.world),
            ctx.world.field,
            default=ctx.world.field.our_goal_center / 2,
        )


def build(call: TacticCall) -> PositionForStart:
    return PositionForStart(call.get("target"))
