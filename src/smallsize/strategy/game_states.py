"""The game-state predicate names, and which changes of game state end the running play.

The play language names the referee situation with one predicate out of
`defaults.GAME_STATE_PREDICATES` (halt, stop, normal_play, team_timeout, our_/their_kickoff,
our_/their_freekick, our_/their_penalty, our_/their_ball_placement). `game_state_name` maps the
game-state layer's phase (by its string value, e.g. ``"kickoff_prepare"``) and side to that name;
`breaks_play` says whether going from one to the other should end the running play (the
contract documented in `smallsize.strategy.selection`).
"""

from __future__ import annotations

__all__ = ["RESTART_STATES", "breaks_play", "game_state_name"]

# Phase value -> predicate stem; the side (ours/theirs) is prefixed where the phase has one.
_PHASES = {
    "halt": "halt",
    "stop": "stop",
    "running": "normal_play",
    "timeout": "team_timeout",
    "kickoff_prepare": "kickoff",
    "kickoff": "kickoff",
    "penalty_prepare": "penalty",
    "penalty": "penalty",
    "free_kick": "freekick",
    "ball_placement": "ball_placement",
}
_SIDED = {"kickoff", "penalty", "freekick", "ball_placement"}

# Restarts whose play runs on into normal play once the ball is kicked.
RESTART_STATES = frozenset(
    f"{side}_{what}" for side in ("our", "their") for what in ("kickoff", "freekick", "penalty")
)


def game_state_name(phase: str, ours: bool | None) -> str:
    """``("kickoff_prepare", True) -> "our_kickoff"``; an unknown phase is ``"stop"``."""
    stem = _PHASES.get(str(phase).lower(), "stop")
    if stem not in _SIDED:
        return stem
    if ours is None:
        return "stop"  # a restart without a side: behave as in STOP
    return f"{'our' if ours else 'their'}_{stem}"


def breaks_play(previous: str | None, current: str) -> bool:
    """Whether the running play ends when the game state goes from ``previous`` to ``current``.

    Any change does, except a restart turning into normal play (its ball was kicked, or its time
    ran out): the restart's play runs on and ends by its own DONE lines or TIMEOUT. The prepare
    and ready halves of a kickoff or penalty are one state here, so NORMAL_START is no change.
    """
    if previous is None or previous == current:
        return False
    return not (previous in RESTART_STATES and current == "normal_play")
