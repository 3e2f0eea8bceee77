"""defend_lane <p1> <p2>: block the ball's way along the lane p1-p2, staying on it.

- The ball is moving and its predicted track crosses the lane: stand where it crosses.
- Otherwise the ball would travel along the lane from its end nearer the ball: stand on the lane
  as near the ball as possible, but `ball_distance` or more from it (robot centre to ball
  centre) so the robot blocks the lane without running into the ball or its owner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import (
    PositioningTactic,
    ball_trajectory,
    ball_velocity,
    ball_xy,
    closest_on_segment,
    resolve_point,
)
from smallsize.tactics.base import TacticContext
from smallsize.world.state import RobotState

__all__ = ["DefendLane", "DefendLaneParams", "build"]


@dataclass(frozen=True)
class DefendLaneParams:
    ball_distance: float = 0.35  # m, centre to ball: blocks the lane, no collision with its owner
    moving_speed: float = 0.5  # m/s: a faster ball is a pass or shot whose track we meet
    samples: int = 101  # points along the lane (a few cm apart)


class DefendLane(PositioningTactic):
    name = "defend_lane"
    label = "defend lane"

    def __init__(self, p1, p2, params: DefendLaneParams | None = None) -> None:
        super().__init__()
        self.p1, self.p2 = p1, p2
        self.params = params or DefendLaneParams()

    def _resolve(self, ctx: TacticContext, p) -> np.ndarray:
        if isinstance(p, tuple | list | np.ndarray):
            return np.asarray(p, float)
        return resolve_point(p, ball_xy(ctx.world), ctx.world.field)

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        a, b = self._resolve(ctx, self.p1), self._resolve(ctx, self.p2)
        ball = ball_xy(ctx.world)
        prm = self.params
        if math.hypot(*ball_velocity(ctx.world)) > prm.moving_speed:
            traj = ball_trajectory(ctx.world)
            t = traj.time_at_line(a, b, segment=True)
            if t is not None:
                return np.asarray(traj.position(t)[:2], float)
        s = np.linspace(0.0, 1.0, prm.samples)[:, None]
        pts = a[None] + s * (b - a)[None]
        d = np.hypot(*(pts - ball).T)
        far = d >= prm.ball_distance
        if not far.any():
            # The whole lane is within reach of the ball: its end farthest from the ball.
            return pts[int(np.argmax(d))]
        near, _ = closest_on_segment(ball, a, b)
        cand = pts[far]
        return cand[int(np.argmin(np.hypot(*(cand - near).T)))]


def build(call: TacticCall) -> DefendLane:
    return DefendLane(call.get("p1"), call.get("p2"))
