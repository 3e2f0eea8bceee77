"""The rules' zones and limits for our robots in each game state (ssl-rules.md §3)."""

from __future__ import annotations

import math
from dataclasses import replace

from smallsize.navigation.rules import NavigationRules
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import WorldState

# A ball rolling faster than this (m/s) while we must keep off it (STOP, their free kick) is
# kept off along the way it rolls in the next MOVING_BALL_HORIZON s, not only where it is: a
# ball bouncing back off the wall behind the goal line ran into robots standing 0.65 m away.
MOVING_BALL_SPEED = 0.3
MOVING_BALL_HORIZON = 1.0  # s


def navigation_rules(game: GameState, world: WorldState, kicker: int | None) -> NavigationRules:
    """The rules' zones and limits for our robots in this game state (ssl-rules.md §3)."""
    rules = _rules(game, world, kicker)
    if rules.ball_keepout is not None and rules.placement is None:
        path = _rolling_path(world)
        if path is not None:
            rules = replace(rules, placement=path, placement_distance=rules.ball_keepout)
    return rules


def _rolling_path(world: WorldState):
    """(from, to) of the ball's roll over the horizon, or None for a ball (nearly) at rest."""
    ball, vel = world.ball.pos, world.ball.vel
    speed = math.hypot(float(vel[0]), float(vel[1]))
    if not (math.isfinite(speed) and math.isfinite(float(ball[0]) + float(ball[1]))):
        return None
    if speed < MOVING_BALL_SPEED:
        return None
    decel = max(-world.field.ball_model.acc_roll, 0.05)
    dist = min(speed * MOVING_BALL_HORIZON, speed * speed / (2.0 * decel))
    start = (float(ball[0]), float(ball[1]))
    end = (start[0] + vel[0] / speed * dist, start[1] + vel[1] / speed * dist)
    return start, end


def _penalty_ball(world: WorldState, ours: bool):
    """Where the penalty line is measured from: the rules say 1 m behind the ball; a ball
    nudged off the mark (by a defender) moves the line only the stricter way."""
    mark = world.field.penalty_mark(ours=not ours)
    ball = world.ball.pos[:2]
    if not (math.isfinite(float(ball[0])) and math.isfinite(float(ball[1]))):
        return None
    if math.hypot(float(ball[0]) - mark[0], float(ball[1]) - mark[1]) > 1.0:
        return None  # not the penalty's ball (a stale or wrong detection): the mark
    x = min(float(ball[0]), float(mark[0])) if ours else max(float(ball[0]), float(mark[0]))
    return (x, float(mark[1]))


def _rules(game: GameState, world: WorldState, kicker: int | None) -> NavigationRules:
    phase, ours = game.phase, game.ours
    ball = world.ball.pos[:2]
    if phase is Phase.HALT:
        return NavigationRules.halted()
    if phase in (Phase.STOP, Phase.TIMEOUT):
        return NavigationRules.stop()
    # Only STOP limits the speed; the preparations that follow it do not (ssl-rules.md §3).
    if phase in (Phase.KICKOFF_PREPARE, Phase.KICKOFF):
        return NavigationRules.kickoff(bool(ours), kicker if ours else None)
    if phase in (Phase.PENALTY_PREPARE, Phase.PENALTY):
        return NavigationRules.penalty(
            world.field, bool(ours), kicker if ours else None, _penalty_ball(world, bool(ours))
        )
    if phase is Phase.FREE_KICK:
        if ours:
            rules = NavigationRules.our_free_kick()
            return replace(rules, exempt=(kicker,)) if kicker is not None else rules
        return NavigationRules.their_free_kick()
    if phase is Phase.BALL_PLACEMENT:
        if ours:
            return NavigationRules()  # we place: no speed limit, defense areas allowed
        target = game.placement_target if game.placement_target is not None else ball
        return NavigationRules.their_placement(ball, target)
    return NavigationRules()
