"""stop: zero velocity. The robot's target is where it is, so navigation brakes it to rest
there (as hard as the motion limits allow) and holds it; its heading is kept. The team zeroes
every command on HALT anyway; this is the playbook's way of saying "do nothing"."""

from __future__ import annotations

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import finite_xy
from smallsize.tactics.base import Intent, Tactic, TacticContext
from smallsize.world.state import RobotState

__all__ = ["Stop", "build"]


class Stop(Tactic):
    name = "stop"

    def __init__(self) -> None:
        super().__init__()
        self._last: np.ndarray | None = None

    def _hold(self, ctx: TacticContext, robot: RobotState) -> np.ndarray:
        # Only the carpet bounds it: a stop must not drive anywhere, but never an off-field target.
        w = ctx.world.field.field_rect
        p = finite_xy(robot.pos)
        return np.array([np.clip(p[0], w.x_min, w.x_max), np.clip(p[1], w.y_min, w.y_max)])

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        p = self._hold(ctx, robot)
        self._last = p
        heading = robot.heading if np.isfinite(robot.heading) else None
        return Intent((float(p[0]), float(p[1])), heading=heading, label="stop")

    def target(self, ctx: TacticContext) -> np.ndarray:
        return self._last if self._last is not None else np.zeros(2)

    def estimated_time(self, ctx: TacticContext, robot: RobotState) -> float:
        return 0.0  # every robot can stop where it is


def build(call: TacticCall) -> Stop:
    return Stop()
