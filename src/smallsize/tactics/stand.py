"""stand: hold the current position, facing the ball.

The spot is where the robot was when it first ran this tactic; a robot pushed off it returns.
A spot the rules forbid now (inside a defense area, too near the ball in STOP) is moved to the
nearest legal one.
"""

from __future__ import annotations

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import PositioningTactic, finite_xy
from smallsize.tactics.base import TacticContext
from smallsize.world.state import RobotState

__all__ = ["Stand", "build"]


class Stand(PositioningTactic):
    name = "stand"
    label = "stand"

    def __init__(self) -> None:
        super().__init__()
        self.spot: np.ndarray | None = None
        self._robot_id: int | None = None

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        if robot is None:
            return self.spot if self.spot is not None else ctx.world.field.our_goal_center / 2
        if self.spot is None or self._robot_id != robot.robot_id:
            # A new robot in the role holds its own spot, not its predecessor's.
            self.spot = finite_xy(robot.pos).copy()
            self._robot_id = robot.robot_id
        return self.spot

    def estimated_time(self, ctx: TacticContext, robot: RobotState) -> float:
        return 0.0  # any robot can stand where it is


def build(call: TacticCall) -> Stand:
    return Stand()
