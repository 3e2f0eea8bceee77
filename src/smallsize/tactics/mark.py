"""mark <opponent> [ball|our_goal|their_goal|shot]: mark an opponent role.

The robot stands `distance` from the marked opponent (led by its velocity over `lookahead`) on
the line from the opponent toward:

    ball        the ball: cuts the pass to it (when the opponent is so close to the ball that
                the marker does not fit between, it has the ball: the marker blocks its shot)
    our_goal    our goal centre: between it and our goal
    their_goal  their goal centre
    shot        where its shot would enter our goal (the bisector of its view of the goal)

The opponent is `ctx.orole_robots[opponent]`. When that role names nobody, or the robot is not
on the field, the marker covers the ball's line to our goal at `fallback_distance` from the
goal instead of standing idle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.strategy.play import Keyword, ORoleRef, TacticCall
from smallsize.tactics._geometry import (
    PositioningTactic,
    ball_xy,
    finite_xy,
    outside_our_area_along,
    robot_radius,
    shot_target,
    unit,
)
from smallsize.tactics.base import TacticContext
from smallsize.world.state import RobotState

__all__ = ["Mark", "MarkParams", "build"]

SIDES = ("ball", "our_goal", "their_goal", "shot")


@dataclass(frozen=True)
class MarkParams:
    # m, centre to centre: two robot radii and a 0.17 m gap cut the line without a crash foul.
    distance: float = 0.35
    lookahead: float = 0.1  # s: lead a moving opponent by our reaction time (best in the sim)
    fallback_distance: float = 1.6  # m from our goal centre on the ball's line, without a target
    area_margin: float = 0.05  # m kept outside our defense area beyond the robot radius
    # m: with less room than this (plus marker and ball) between opponent and ball, it has the ball
    has_ball_gap: float = 0.05


class Mark(PositioningTactic):
    name = "mark"
    label = "mark"

    def __init__(self, orole: int, side: str = "shot", params: MarkParams | None = None) -> None:
        super().__init__()
        if side not in SIDES:
            raise ValueError(f"mark side must be one of {SIDES}, got {side!r}")
        self.orole, self.side = orole, side
        self.params = params or MarkParams()

    def opponent(self, ctx: TacticContext) -> RobotState | None:
        rid = ctx.orole_robots.get(self.orole)
        return None if rid is None else ctx.world.their_robot(rid)

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        f = ctx.world.field
        prm = self.params
        ball = ball_xy(ctx.world)
        goal = f.our_goal_center
        r = robot_radius(f)
        opp = self.opponent(ctx)
        if opp is None:
            self.debug["opponent"] = None
            p = goal + prm.fallback_distance * unit(ball - goal if ball[0] > goal[0] else (1, 0))
            return outside_our_area_along(f, p, goal, r + prm.area_margin)
        self.debug["opponent"] = opp.robot_id
        o = finite_xy(opp.pos, fallback=ball) + prm.lookahead * finite_xy(opp.vel)
        side = self.side
        room = prm.distance + r + f.ball_radius + prm.has_ball_gap
        if side == "ball" and math.hypot(*(ball - o)) < room:
            side = "shot"  # it has the ball (no room between them): block its shot instead
        anchor = {
            "ball": ball,
            "our_goal": goal,
            "their_goal": f.their_goal_center,
            "shot": shot_target(f, o),
        }[side]
        to = anchor - o
        p = o + prm.distance * unit(to if math.hypot(*to) > 1e-9 else goal - o)
        return outside_our_area_along(f, p, goal, r + prm.area_margin)


def build(call: TacticCall) -> Mark:
    opp = call.get("opponent")
    side = call.get("side")
    orole = opp.orole if isinstance(opp, ORoleRef) else 1
    return Mark(orole, side.word if isinstance(side, Keyword) else "shot")
