"""position_for_loose_ball [region]: support, be near where a loose ball goes.

The active robot runs for the ball; this one waits `standoff` from where the ball will be in
`horizon` seconds (or where it stops, if sooner), on the side of our goal: it gets the ball if
the active robot misses it, and stands between an opponent that wins it and our goal. With a
region, the spot is kept inside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import (
    PositioningTactic,
    ball_trajectory,
    ball_xy,
    clamp_to_region,
    finite_xy,
    resolve_region,
    unit,
)
from smallsize.tactics.base import TacticContext
from smallsize.world.state import RobotState

__all__ = ["PositionForLooseBall", "PositionForLooseBallParams", "build"]


@dataclass(frozen=True)
class PositionForLooseBallParams:
    horizon: float = 1.0  # s ahead: about when the active robot reaches a rolling ball
    standoff: float = 0.8  # m from the predicted ball: close, but out of the active robot's way


class PositionForLooseBall(PositioningTactic):
    name = "position_for_loose_ball"
    label = "position for loose ball"

    def __init__(self, region=None, params: PositionForLooseBallParams | None = None) -> None:
        super().__init__()
        self.region_arg = region
        self.params = params or PositionForLooseBallParams()

    def predicted_ball(self, ctx: TacticContext) -> np.ndarray:
        traj = ball_trajectory(ctx.world)
        t = min(ctx.t + self.params.horizon, traj.stop_time)
        return finite_xy(traj.position(max(t, traj.t0))[:2], fallback=ball_xy(ctx.world))

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        f = ctx.world.field
        b = self.predicted_ball(ctx)
        w = f.field_rect
        b = np.array([np.clip(b[0], w.x_min, w.x_max), np.clip(b[1], w.y_min, w.y_max)])
        to_goal = unit(f.our_goal_center - b)
        if not np.any(to_goal):
            to_goal = np.array([-1.0, 0.0])
        p = b + self.params.standoff * to_goal
        return clamp_to_region(resolve_region(self.region_arg, ball_xy(ctx.world), f), p)


def build(call: TacticCall) -> PositionForLooseBall:
    return PositionForLooseBall(call.get("region"))
