"""defend_line <p1> <p2> [dmin] [dmax]: on the segment p1-p2, block the ball's line to our goal,
dmin..dmax from the ball.

The ideal spot is where the ball's shot line (the bisector of the angle the ball sees of our
goal) crosses the segment, or the segment point nearest that line when it does not cross. Only
segment points dmin..dmax from the ball are allowed; the robot takes the allowed point nearest
the ideal one (or, when none is allowed, the point that misses the distance band least).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import (
    PositioningTactic,
    ball_xy,
    number,
    outside_our_area_along,
    resolve_point,
    robot_radius,
    segment_distances,
    shot_target,
)
from smallsize.tactics.base import TacticContext
from smallsize.world.state import RobotState

__all__ = ["DefendLine", "DefendLineParams", "build", "defend_line_target"]


@dataclass(frozen=True)
class DefendLineParams:
    samples: int = 121  # points tried along the segment (a few cm apart on a field-wide line)
    area_margin: float = 0.05  # m kept outside our defense area beyond the robot radius


def defend_line_target(
    ctx: TacticContext,
    p1: np.ndarray,
    p2: np.ndarray,
    dmin: float,
    dmax: float,
    params: DefendLineParams = DefendLineParams(),
) -> np.ndarray:
    f = ctx.world.field
    ball = ball_xy(ctx.world)
    aim = shot_target(f, ball)
    s = np.linspace(0.0, 1.0, params.samples)[:, None]
    pts = p1[None] + s * (p2 - p1)[None]
    # How far each point is from the shot line: 0 where the segment crosses it.
    off_line = segment_distances(pts, ball, aim)
    d_ball = np.hypot(*(pts - ball).T)
    lo, hi = min(dmin, dmax), max(dmin, dmax)
    band_miss = np.maximum(lo - d_ball, 0.0) + np.maximum(d_ball - hi, 0.0)
    # The distance band first (a hard limit), then closeness to the shot line.
    cost = band_miss * 100.0 + off_line
    p = pts[int(np.argmin(cost))]
    return outside_our_area_along(f, p, f.our_goal_center, robot_radius(f) + params.area_margin)


class DefendLine(PositioningTactic):
    name = "defend_line"
    label = "defend line"

    def __init__(
        self, p1, p2, dmin: float = 0.0, dmax: float = 20.0, params: DefendLineParams | None = None
    ) -> None:
        super().__init__()
        self.p1, self.p2 = p1, p2  # play Points (resolved each frame) or (x, y) pairs
        self.dmin, self.dmax = dmin, dmax
        self.params = params or DefendLineParams()

    def _resolve(self, ctx: TacticContext, p) -> np.ndarray:
        if isinstance(p, tuple | list | np.ndarray):
            return np.asarray(p, float)
        return resolve_point(p, ball_xy(ctx.world), ctx.world.field)

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        return defend_line_target(
            ctx,
            self._resolve(ctx, self.p1),
            self._resolve(ctx, self.p2),
            self.dmin,
            self.dmax,
            self.params,
        )


def build(call: TacticCall) -> DefendLine:
    return DefendLine(
        call.get("p1"), call.get("p2"), number(call, "dmin", 0.0), number(call, "dmax", 20.0)
    )
