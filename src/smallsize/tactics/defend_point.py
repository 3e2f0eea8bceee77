"""defend_point <center> [dmin] [dmax]: stand between the point and our goal, dmin..dmax from it.

Allowed spots: dmin..dmax from the point and no farther from our goal than the point is (the
"between the point and our goal" of the contract). Among them the robot takes the one on the
ball's shot line (the bisector of the angle the ball sees of our goal) nearest the ball, which
blocks the widest part of the shot; when the shot line misses the allowed spots, the allowed
spot nearest the line. With the ball as the point (``{B 0 0} 0.65 0.9``) that is dmin in front
of the ball toward our goal.
"""

from __future__ import annotations

import functools
import math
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

__all__ = ["DefendPoint", "DefendPointParams", "build", "defend_point_target"]


@dataclass(frozen=True)
class DefendPointParams:
    line_samples: int = 200  # points tried along the shot line (4.5 cm apart over 9 m)
    area_samples: int = 15  # per ring and per ray when the shot line misses the allowed spots
    area_margin: float = 0.05  # m kept outside our defense area beyond the robot radius


@functools.lru_cache(maxsize=8)
def _line_steps(n: int) -> np.ndarray:
    """np.linspace(0, 1, n) as a read-only (n, 1) column, built once per n."""
    s = np.linspace(0.0, 1.0, n)[:, None]
    s.flags.writeable = False
    return s


@functools.lru_cache(maxsize=8)
def _fan(n: int) -> np.ndarray:
    """np.linspace(-pi/2, pi/2, n), read-only, built once per n."""
    a = np.linspace(-math.pi / 2, math.pi / 2, n)
    a.flags.writeable = False
    return a


@functools.lru_cache(maxsize=64)
def _radii(dmin: float, dmax: float, n: int) -> np.ndarray:
    """np.linspace(dmin, dmax, n), read-only, built once per (dmin, dmax, n)."""
    r = np.linspace(dmin, dmax, n)
    r.flags.writeable = False
    return r


def defend_point_target(
    ctx: TacticContext,
    center: np.ndarray,
    dmin: float,
    dmax: float,
    params: DefendPointParams = DefendPointParams(),
) -> np.ndarray:
    f = ctx.world.field
    ball = ball_xy(ctx.world)
    goal = f.our_goal_center
    dmin, dmax = max(0.0, min(dmin, dmax)), max(dmin, dmax, 0.0)
    c_goal = math.hypot(*(center - goal))
    aim = shot_target(f, ball)
    # 1. Spots on the shot line from the ball to where it would enter the goal.
    s = _line_steps(params.line_samples)
    line = ball[None] + s * (aim - ball)[None]
    d_c = np.hypot(*(line - center).T)
    d_g = np.hypot(*(line - goal).T)
    ok = (d_c >= dmin - 1e-9) & (d_c <= dmax + 1e-9) & (d_g <= c_goal + 1e-9)
    if ok.any():
        p = line[int(np.argmax(ok))]  # the first allowed one from the ball
    else:
        # 2. The allowed spot nearest the shot line: rings around the point, on its goal side.
        to_goal = math.atan2(*(goal - center)[::-1]) if c_goal > 1e-9 else math.pi
        ang = to_goal + _fan(params.area_samples)
        rad = _radii(dmin, dmax, params.area_samples)
        cand = (
            center[None, None]
            + rad[None, :, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)[:, None, :]
        )
        cand = cand.reshape(-1, 2)
        keep = np.hypot(*(cand - goal).T) <= c_goal + 1e-9
        cand = cand[keep] if keep.any() else cand
        dist = segment_distances(cand, ball, aim)
        p = cand[int(np.argmin(dist))]
    r = robot_radius(f)
    return outside_our_area_along(f, p, goal, r + params.area_margin)


class DefendPoint(PositioningTactic):
    name = "defend_point"
    label = "defend point"

    def __init__(
        self, center, dmin: float = 0.0, dmax: float = 1.0, params: DefendPointParams | None = None
    ) -> None:
        super().__init__()
        self.center = center  # a play Point (resolved each frame) or an (x, y) pair
        self.dmin, self.dmax = dmin, dmax
        self.params = params or DefendPointParams()

    def resolved_center(self, ctx: TacticContext) -> np.ndarray:
        ball = ball_xy(ctx.world)
        if isinstance(self.center, tuple | list | np.ndarray):
            return np.asarray(self.center, float)
        return resolve_point(self.center, ball, ctx.world.field)

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        c = self.resolved_center(ctx)
        return defend_point_target(ctx, c, self.dmin, self.dmax, self.params)


def build(call: TacticCall) -> DefendPoint:
    return DefendPoint(call.get("center"), number(call, "dmin", 0.0), number(call, "dmax", 1.0))
