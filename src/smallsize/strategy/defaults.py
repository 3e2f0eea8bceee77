"""The default vocabulary: the predicates and tactics the shipped playbook is written against.

Predicates are algorithms.md §1.1's list plus the game-state ones; tactics are §1.2's vocabulary
plus the passing ones (issue 7). The docs below are the contract for the layers that implement
them (evaluation/ for predicates, tactics/ for tactics). Distances are metres, times seconds.
"""

from __future__ import annotations

from smallsize.strategy.play import Keyword, Number
from smallsize.strategy.registry import (
    ArgKind,
    ParamSpec,
    PredicateRegistry,
    PredicateSpec,
    TacticRegistry,
    TacticSpec,
)

__all__ = [
    "GAME_STATE_PREDICATES",
    "default_predicate_registry",
    "default_predicates",
    "default_tactic_registry",
    "default_tactics",
]

_GS = "game state"
_POS = "possession"
_REG = "ball region"

# Exactly one of these is true at any time (the game-state layer's referee state machine).
GAME_STATE_PREDICATES = (
    "halt",
    "stop",
    "normal_play",
    "team_timeout",
    "our_kickoff",
    "their_kickoff",
    "our_freekick",
    "their_freekick",
    "our_penalty",
    "their_penalty",
    "our_ball_placement",
    "their_ball_placement",
)


def _x(name: str = "x") -> ParamSpec:
    return ParamSpec(name, ArgKind.NUMBER, unit="m")


def default_predicates() -> tuple[PredicateSpec, ...]:
    P = PredicateSpec
    return (
        # Game state: from the referee command and the ball (exactly one is true).
        P("halt", doc="HALT: nothing may move", category=_GS),
        P("stop", doc="STOP (also pre-positioning before next_command)", category=_GS),
        P(
            "normal_play",
            doc="the ball is in play: after NORMAL_START/FORCE_START, or once a restart's "
            "ball has moved (or its time ran out)",
            category=_GS,
        ),
        P("team_timeout", doc="TIMEOUT_YELLOW/TIMEOUT_BLUE, either team", category=_GS),
        P(
            "our_kickoff",
            doc="PREPARE_KICKOFF for us, and its NORMAL_START until the ball is in play",
            category=_GS,
        ),
        P("their_kickoff", doc="as our_kickoff, for them", category=_GS),
        P(
            "our_freekick",
            doc="DIRECT_FREE (or INDIRECT_FREE) for us, ball not yet in play",
            category=_GS,
        ),
        P("their_freekick", doc="as our_freekick, for them", category=_GS),
        P(
            "our_penalty",
            doc="PREPARE_PENALTY for us, and its NORMAL_START until the ball is in play",
            category=_GS,
        ),
        P("their_penalty", doc="as our_penalty, for them", category=_GS),
        P("our_ball_placement", doc="BALL_PLACEMENT for us", category=_GS),
        P("their_ball_placement", doc="BALL_PLACEMENT for them", category=_GS),
        # Possession (the evaluation layer decides, with hysteresis).
        P("our_ball", doc="one of our robots controls the ball", category=_POS),
        P("their_ball", doc="an opponent controls the ball", category=_POS),
        P("loose_ball", doc="nobody controls the ball", category=_POS),
        P(
            "offense",
            doc="we control the ball, or it is loose and we reach it first",
            category=_POS,
        ),
        P("defense", doc="not offense", category=_POS),
        # Ball regions (team frame: our goal at -x).
        P("their_side", doc="ball x > 0", category=_REG),
        P("our_side", doc="ball x < 0", category=_REG),
        P("midfield", doc="|ball x| < a third of the half length", category=_REG),
        P(
            "in_our_corner",
            doc="ball within 1/4 of the field length of our goal line and outside the goal width "
            "plus a margin",
            category=_REG,
        ),
        P("in_their_corner", doc="as in_our_corner, at their goal line", category=_REG),
        P("ball_x_gt", (_x(),), doc="ball x > x", category=_REG),
        P("ball_x_lt", (_x(),), doc="ball x < x", category=_REG),
        P("ball_absy_gt", (_x("y"),), doc="|ball y| > y", category=_REG),
        P("ball_absy_lt", (_x("y"),), doc="|ball y| < y", category=_REG),
        P(
            "near_their_goal",
            (_x("d"),),
            doc="ball within d m of their goal centre",
            category=_REG,
        ),
        P(
            "shot_open",
            (_x("deg"),),
            doc="a gap of at least deg degrees on their goal that no opponent closes before a "
            "shot from the ball arrives",
            category=_REG,
        ),
        P(
            "n_opponents_our_side",
            (ParamSpec("n", ArgKind.INTEGER, minimum=0, maximum=11),),
            doc="at least n opponents (their goalie excluded) have x < 0",
            category="count",
        ),
    )


def default_predicate_registry() -> PredicateRegistry:
    """A fresh registry of `default_predicates` (the caller may add or remove entries)."""
    return PredicateRegistry(default_predicates())


# Reused parameter shapes.
def _pt(name: str) -> ParamSpec:
    return ParamSpec(name, ArgKind.POINT)


def _region(doc: str = "where to look; the tactic's own default when left out") -> ParamSpec:
    return ParamSpec("region", ArgKind.REGION, optional=True, doc=doc)


def _dist(name: str, default: float, doc: str) -> ParamSpec:
    return ParamSpec(
        name,
        ArgKind.NUMBER,
        optional=True,
        default=Number(default),
        minimum=0.0,
        unit="m",
        doc=doc,
    )


_SPEED = ParamSpec(
    "speed",
    ArgKind.NUMBER,
    optional=True,
    minimum=0.0,
    maximum=6.5,
    unit="m/s",
    doc="kick speed; the tactic chooses when left out",
)


def default_tactics() -> tuple[TacticSpec, ...]:
    T = TacticSpec
    return (
        # Ball handling ("active"): its outcome sequences the play.
        T(
            "shoot",
            (
                ParamSpec(
                    "mode",
                    ArgKind.KEYWORD,
                    optional=True,
                    default=Keyword("aim"),
                    choices=("aim", "noaim", "deflect"),
                    doc="aim: delta-margin aim at the widest free angle; noaim: kick at once; "
                    "deflect: redirect a moving ball",
                ),
            ),
            flags=frozenset({"chip"}),
            options=(_SPEED,),
            active=True,
            doc="get the ball and shoot at their goal; Succeeded when the ball is kicked",
        ),
        T(
            "pass",
            (ParamSpec("target", ArgKind.ROLE, doc="the receiving role"),),
            options=(_SPEED,),
            active=True,
            doc="flat pass to a role; waits for the receiver's ready signal; Succeeded on the kick",
        ),
        T(
            "chip_pass",
            (ParamSpec("target", ArgKind.ROLE, doc="the receiving role"),),
            options=(_SPEED,),
            active=True,
            doc="chip pass over blockers to a role; Succeeded on the kick",
        ),
        T(
            "receive_pass",
            (_region("where to wait for the pass (position_for_pass evaluation inside it)"),),
            active=True,
            doc="get open for and receive a flat pass; announces ready to the passer",
        ),
        T(
            "receive_chip",
            (_region("where to wait for the chip"),),
            active=True,
            doc="get open for and receive a chip pass",
        ),
        T(
            "receive_deflection",
            (_region("where to take the deflection point"),),
            active=True,
            doc="get to a deflection point, announce ready to the passer, and redirect the pass "
            "at the goal (position_for_deflection + one_touch in one tactic)",
        ),
        T(
            "one_touch",
            active=True,
            doc="after receive_pass: intercept the pass on its way and redirect it into the goal "
            "at once (one-touch aim)",
        ),
        T(
            "header",
            active=True,
            doc="intercept a chipped ball at half the robot's height and reflect it to the goal",
        ),
        T("steal", active=True, doc="take the ball from the opponent that has it"),
        T("clear", active=True, doc="get the ball away from our goal (kick or chip upfield)"),
        T("active_def", active=True, doc="go to the ball and clear or steal, whichever fits"),
        T(
            "dribble_to_shoot",
            (_region("where to dribble to before shooting"),),
            active=True,
            doc="dribble (within the 1 m rule) to a spot with a better shot, then shoot",
        ),
        T(
            "place_ball",
            active=True,
            doc="our ball placement: the ball to designated_position within 0.15 m; Succeeded "
            "when placed and released",
        ),
        T(
            "position_for_kick",
            (ParamSpec("target", ArgKind.POINT, optional=True, doc="where the kick will go"),),
            active=True,
            doc="the kicker of our restart gets behind the ball; Succeeded when the restart is "
            "ready (free kick command, or NORMAL_START after a kickoff) and it is in place",
        ),
        T(
            "position_for_penalty",
            active=True,
            doc="the penalty kicker (ours) or the robot nearest the mark (theirs) takes its legal "
            "place; ours Succeeds at NORMAL_START",
        ),
        # Positioning.
        T(
            "position_for_start",
            (_pt("target"),),
            doc="go to the legal spot nearest the target for the current restart (kickoff: own "
            "half outside the centre circle; penalty: 1 m behind the ball; STOP: 0.5 m away)",
        ),
        T(
            "position_for_pass",
            (
                _region("where to get open"),
                ParamSpec(
                    "kind",
                    ArgKind.KEYWORD,
                    optional=True,
                    default=Keyword("any"),
                    choices=("any", "one_touch", "turn", "chip", "header"),
                    doc="which pass-and-shoot score to maximise (issue 7)",
                ),
            ),
            doc="support: go where a pass followed by a shot is best",
        ),
        T("position_for_deflection", (_region(),), doc="support: get open for a one-touch"),
        T("position_for_rebound", (_region(),), doc="support: wait for a rebound off the goalie"),
        T("position_for_loose_ball", (_region(),), doc="support: be near where a loose ball goes"),
        # Defence.
        T("goalie", doc="the goalkeeper: cover the shot cone, intercept, clear"),
        T(
            "defend_point",
            (
                _pt("center"),
                _dist("dmin", 0.0, "closest to the point"),
                _dist("dmax", 1.0, "farthest from the point"),
            ),
            doc="stand between the point and our goal, dmin..dmax from the point",
        ),
        T(
            "defend_lane",
            (_pt("p1"), _pt("p2")),
            doc="block the ball's way along the lane p1-p2, staying on it",
        ),
        T(
            "defend_line",
            (
                _pt("p1"),
                _pt("p2"),
                _dist("dmin", 0.0, "closest to the ball"),
                _dist("dmax", 20.0, "farthest from the ball"),
            ),
            doc="on the segment p1-p2, block the ball's line to our goal, dmin..dmax from the ball",
        ),
        T("block", doc="block shots just outside our defense area, beside the goalie"),
        T(
            "mark",
            (
                ParamSpec("opponent", ArgKind.OROLE),
                ParamSpec(
                    "side",
                    ArgKind.KEYWORD,
                    optional=True,
                    default=Keyword("shot"),
                    choices=("ball", "our_goal", "their_goal", "shot"),
                    doc="which line to stand on: from the ball, our goal, their goal, or its shot",
                ),
            ),
            doc="mark an opponent role",
        ),
        # Utility.
        T(
            "position",
            (
                _pt("target"),
                ParamSpec("heading", ArgKind.NUMBER, optional=True, unit="rad"),
            ),
            doc="go to a point (facing the ball, or the heading)",
        ),
        T("stand", doc="hold the current position, facing the ball"),
        T("stop", doc="zero velocity"),
        T(
            "velocity",
            (
                ParamSpec("vx", ArgKind.NUMBER, unit="m/s"),
                ParamSpec("vy", ArgKind.NUMBER, unit="m/s"),
                ParamSpec(
                    "omega", ArgKind.NUMBER, optional=True, default=Number(0.0), unit="rad/s"
                ),
            ),
            doc="drive at a fixed velocity (tests and calibration)",
        ),
        T("success", active=True, doc="reports Succeeded at once (advances the play)"),
        T("complete", active=True, doc="reports Completed at once (advances the play)"),
    )


def default_tactic_registry() -> TacticRegistry:
    """A fresh registry of `default_tactics` (the caller may add or remove entries)."""
    return TacticRegistry(default_tactics())
