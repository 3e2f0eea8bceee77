"""block: block shots just outside our defense area, beside the goalie.

Seen from the ball, the goal mouth is an interval of directions. The goalie's body shadows part
of it, and so does every blocker that already chose its spot this frame (shared through
`ctx.shared["block_claims"]`, so two blockers split the goal instead of stacking). The blocker
takes the widest part left open, and stands where the ray from the ball to the middle of that
part meets our defense area grown by its radius and a margin: just outside the area, on the
line of the shots the goalie cannot reach. With no goalie on the field it covers the middle of
the goal. A ball inside that grown area cannot be blocked from outside it: the blocker waits on
the area's edge between the ball and the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics._geometry import (
    PositioningTactic,
    ball_xy,
    goal_cone,
    our_defense_area,
    outside_our_area_along,
    robot_radius,
)
from smallsize.tactics.base import Intent, TacticContext
from smallsize.world.state import RobotState

__all__ = ["Block", "BlockParams", "build", "open_intervals"]

CLAIMS = "block_claims"  # ctx.shared key: {"t": frame time, "claims": [(robot_id, lo, hi)]}


@dataclass(frozen=True)
class BlockParams:
    area_margin: float = 0.08  # m between the robot's edge and our defense area: no foul, room
    keep_side: float = 0.2  # the other open part must be 20 % wider to switch sides (no jitter)


def open_intervals(lo: float, hi: float, shadows: list[tuple[float, float]]):
    """The parts of [lo, hi] not covered by any shadow interval, widest first."""
    parts = [(lo, hi)]
    for s0, s1 in shadows:
        nxt = []
        for a, b in parts:
            if s1 <= a or s0 >= b:
                nxt.append((a, b))
                continue
            if s0 > a:
                nxt.append((a, s0))
            if s1 < b:
                nxt.append((s1, b))
        parts = nxt
    return sorted(parts, key=lambda p: p[1] - p[0], reverse=True)


def _shadow(ball: np.ndarray, pos: np.ndarray, radius: float, ref: float):
    d = math.hypot(*(pos - ball))
    if d < 1e-6:
        return None
    half = math.asin(min(1.0, radius / d))
    c = ref + math.remainder(math.atan2(pos[1] - ball[1], pos[0] - ball[0]) - ref, 2 * math.pi)
    return (c - half, c + half)


def entry_point(field, ball: np.ndarray, aim: np.ndarray, margin: float) -> np.ndarray:
    """Where the segment ball -> aim first enters our defense area grown by `margin`."""
    a = our_defense_area(field)
    x1, y1 = a.x_max + margin, a.y_max + margin
    if ball[0] < x1 and abs(ball[1]) < y1:
        return outside_our_area_along(field, ball, field.our_goal_center, margin)
    d = aim - ball
    ts = []
    if abs(d[0]) > 1e-12:
        t = (x1 - ball[0]) / d[0]
        if 0.0 <= t <= 1.0 and abs(ball[1] + t * d[1]) <= y1:
            ts.append(t)
    for yb in (y1, -y1):
        if abs(d[1]) > 1e-12:
            t = (yb - ball[1]) / d[1]
            if 0.0 <= t <= 1.0 and ball[0] + t * d[0] <= x1:
                ts.append(t)
    if not ts:
        return outside_our_area_along(field, aim, field.our_goal_center, margin)
    return ball + min(ts) * d


class Block(PositioningTactic):
    name = "block"
    label = "block"

    def __init__(self, params: BlockParams | None = None) -> None:
        super().__init__()
        self.params = params or BlockParams()
        self._side: float | None = None  # the direction (rad, from the ball) blocked last frame

    def _claims(self, ctx: TacticContext, robot_id: int | None) -> list[tuple[float, float]]:
        entry = ctx.shared.get(CLAIMS)
        if not entry or entry.get("t") != ctx.t:
            return []
        return [(lo, hi) for rid, lo, hi in entry["claims"] if rid != robot_id]

    def _aim(self, ctx: TacticContext, robot: RobotState | None):
        f = ctx.world.field
        ball = ball_xy(ctx.world)
        lo, hi = goal_cone(f, ball)
        ref = 0.5 * (lo + hi)
        rad = robot_radius(f) + f.ball_radius
        shadows = []
        keeper = ctx.world.our_robot(ctx.goalie_id) if ctx.goalie_id is not None else None
        if keeper is not None and (robot is None or keeper.robot_id != robot.robot_id):
            s = _shadow(ball, keeper.pos, rad, ref)
            if s is not None:
                shadows.append(s)
        rid = robot.robot_id if robot is not None else None
        for c0, c1 in self._claims(ctx, rid):
            shadows.append(
                (
                    ref + math.remainder(c0 - ref, 2 * math.pi),
                    ref + math.remainder(c1 - ref, 2 * math.pi),
                )
            )
        parts = open_intervals(lo, hi, shadows) or [(lo, hi)]
        best = parts[0]
        if self._side is not None and len(parts) > 1:
            # Stay on last frame's side unless the other part is clearly wider.
            side = ref + math.remainder(self._side - ref, 2 * math.pi)
            for p in parts:
                if p[0] - 1e-3 <= side <= p[1] + 1e-3:
                    if (best[1] - best[0]) <= (p[1] - p[0]) * (1.0 + self.params.keep_side):
                        best = p
                    break
        return best

    def choose(self, ctx: TacticContext, robot: RobotState | None) -> np.ndarray:
        f = ctx.world.field
        ball = ball_xy(ctx.world)
        lo, hi = self._aim(ctx, robot)
        ang = 0.5 * (lo + hi)
        # The aim point on the goal line in direction `ang` from the ball.
        x_line = -f.half_length
        dx = math.cos(ang)
        if dx < -1e-6 and ball[0] > x_line:
            t = (x_line - ball[0]) / dx
            aim = ball + t * np.array([dx, math.sin(ang)])
        else:
            aim = f.our_goal_center
        margin = robot_radius(f) + self.params.area_margin
        return entry_point(f, ball, aim, margin)

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        intent = super().step(ctx, robot)
        lo, hi = self._aim(ctx, robot)
        self._side = 0.5 * (lo + hi)
        # Tell later blockers of this frame which part of the goal this robot shadows.
        f = ctx.world.field
        ball = ball_xy(ctx.world)
        s = _shadow(ball, np.asarray(intent.pos), robot_radius(f) + f.ball_radius, self._side)
        if s is not None:
            entry = ctx.shared.get(CLAIMS)
            if not entry or entry.get("t") != ctx.t:
                entry = {"t": ctx.t, "claims": []}
                ctx.shared[CLAIMS] = entry
            entry["claims"] = [c for c in entry["claims"] if c[0] != robot.robot_id]
            entry["claims"].append((robot.robot_id, s[0], s[1]))
        return intent


def build(call: TacticCall) -> Block:
    return Block()
