"""The rules' zones and limits for our robots in each game state (ssl-rules.md §3)."""

from __future__ import annotations

from dataclasses import replace

from smallsize.navigation.rules import NavigationRules
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import WorldState


def navigation_rules(game: GameState, world: WorldState, kicker: int | None) -> NavigationRules:
    """The rules' zones and limits for our robots in this game state (ssl-rules.md §3)."""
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
        return NavigationRules.penalty(world.field, bool(ours), kicker if ours else None)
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
