"""No double touch (ssl-rules.md §3): after our free kick or kick-off, the kicker must not touch
the ball again until another robot has touched it or the game has stopped.

The kicking tactic records the kick with `note_restart_kick`; the record lives in the team's
shared dict (`ctx.shared["restart_kicker"]`) so every tactic the kicker runs next, and role
assignment, can see it. `double_touch_forbidden` answers "may this robot play the ball?" and
clears the record once another robot touched the ball or play stopped. `keep_away` is what a
kicker under the ban does: back off the ball, facing it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from smallsize.skills.ball import BALL_RADIUS, ROBOT_RADIUS, BallView
from smallsize.skills.base import make_intent
from smallsize.skills.legal import ball_keepout, legal_point
from smallsize.tactics.base import Intent
from smallsize.world.game_state import Phase
from smallsize.world.state import RobotState

__all__ = [
    "RestartKick",
    "double_touch_forbidden",
    "infer_restart_kick",
    "keep_away",
    "note_restart_kick",
]

KEY = "restart_kicker"
# Another robot this close (centre to ball centre, m) counts as touching the ball.
TOUCH_DISTANCE = ROBOT_RADIUS + BALL_RADIUS + 0.012
KEEP_AWAY = 0.35  # m, robot centre to ball while the ban holds


@dataclass(frozen=True)
class RestartKick:
    robot_id: int
    t: float
    ball_pos: tuple[float, float]
    # The referee command the kick belonged to: any later command (STOP, a new restart) ends
    # the ban even when no tactic asked during the stoppage.
    command_counter: int | None = None


def note_restart_kick(ctx, robot_id: int, ball_xy) -> None:
    counter = None if ctx.game is None else ctx.game.command_counter
    ctx.shared[KEY] = RestartKick(robot_id, ctx.t, (float(ball_xy[0]), float(ball_xy[1])), counter)


def infer_restart_kick(ctx, reach: float = 0.3, moving: float = 0.2) -> int | None:
    """Our restart just came into play without a tactic noting its kick (a robot nudged the
    ball while positioning, say): the robot of ours nearest the ball, within `reach` m, made
    the one touch if the ball moves (faster than `moving` m/s). Notes it and returns its id
    (None when nobody was that close or the ball lies still: it came into play by the clock)."""
    rec = ctx.shared.get(KEY)
    game = ctx.game
    if (
        isinstance(rec, RestartKick)
        and game is not None
        and (rec.command_counter == game.command_counter)
    ):
        return None  # already noted by the kicking tactic
    bp = np.asarray(ctx.world.ball.pos, float)[:2]
    bv = np.asarray(ctx.world.ball.vel, float)[:2]
    # A ball at rest came into play by the clock, not by a touch: nobody is banned.
    if not (np.all(np.isfinite(bp)) and math.hypot(*bv) > moving):
        return None
    near = [
        (math.hypot(*(r.pos - bp)), r.robot_id)
        for r in ctx.world.ours
        if np.all(np.isfinite(r.pos))
    ]
    if not near or min(near)[0] > reach:
        return None
    robot_id = min(near)[1]
    note_restart_kick(ctx, robot_id, bp)
    return robot_id


def double_touch_forbidden(ctx, robot_id: int, ball: BallView | None = None) -> bool:
    """True while `robot_id` kicked our restart and nobody else touched the ball since."""
    rec = ctx.shared.get(KEY)
    if not isinstance(rec, RestartKick):
        return False
    game = ctx.game
    if (
        game is not None
        and rec.command_counter is not None
        and (game.command_counter != rec.command_counter)
    ):
        ctx.shared.pop(KEY, None)  # a new command since our kick: the ban ended with it
        return False
    if game is not None and game.phase in (
        Phase.HALT,
        Phase.STOP,
        Phase.BALL_PLACEMENT,
        Phase.KICKOFF_PREPARE,
        Phase.PENALTY_PREPARE,
        Phase.TIMEOUT,
    ):
        ctx.shared.pop(KEY, None)  # the game stopped: the ban ends
        return False
    world = ctx.world
    bp = np.asarray(world.ball.pos, float)[:2] if ball is None else ball.pos
    if np.all(np.isfinite(bp)) and ctx.t > rec.t + 0.05:
        others = [r for r in world.ours if r.robot_id != rec.robot_id] + list(world.theirs)
        for r in others:
            if np.all(np.isfinite(r.pos)) and math.hypot(*(r.pos - bp)) < TOUCH_DISTANCE:
                ctx.shared.pop(KEY, None)  # someone else touched it
                return False
    return rec.robot_id == robot_id


def keep_away(ctx, robot: RobotState, ball: BallView, label: str = "no double touch") -> Intent:
    """Back off the ball (it may not be touched again), facing it."""
    if not ball.known:
        return make_intent(robot.pos, robot.heading, fallback=robot.pos, label=label)
    rel = robot.pos - ball.pos
    d = float(math.hypot(*rel))
    direction = rel / d if d > 1e-6 else np.array([-1.0, 0.0])
    keep = max(KEEP_AWAY, ball_keepout(ctx.game))
    spot = robot.pos if d >= keep else ball.pos + direction * keep
    if ball.speed > 0.3:
        # A ball coming at us (a rebound): step off its path.
        v = ball.vel / ball.speed
        along = float(rel @ v)
        across = float(rel[0] * v[1] - rel[1] * v[0])
        if along > 0.0 and abs(across) < 0.3 and along < 2.0:
            side = np.array([v[1], -v[0]]) * (1.0 if across >= 0 else -1.0)
            spot = robot.pos + side * (0.35 - abs(across))
    spot = legal_point(ctx, robot.robot_id, spot)
    face = math.atan2(*(ball.pos - spot)[::-1])
    return make_intent(spot, face, avoid_ball=True, fallback=robot.pos, label=label)
