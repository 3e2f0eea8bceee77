"""Registries: the default vocabularies, custom ones, and binding predicate implementations."""

from __future__ import annotations

import pytest

from smallsize.strategy import (
    GAME_STATE_PREDICATES,
    ArgKind,
    ParamSpec,
    PlayParseError,
    PredicateRegistry,
    PredicateSpec,
    TacticRegistry,
    TacticSpec,
    default_predicate_registry,
    default_tactic_registry,
    parse_play,
)

ISSUE_PREDICATES = {
    "offense",
    "defense",
    "their_ball",
    "our_ball",
    "loose_ball",
    "their_side",
    "our_side",
    "midfield",
    "our_kickoff",
    "their_kickoff",
    "our_freekick",
    "their_freekick",
    "our_penalty",
    "their_penalty",
    "ball_x_gt",
    "ball_x_lt",
    "ball_absy_gt",
    "ball_absy_lt",
    "in_our_corner",
    "in_their_corner",
    "n_opponents_our_side",
    "our_ball_placement",
    "their_ball_placement",
    "stop",
    "halt",
    "normal_play",
}
ISSUE_TACTICS = {
    "goalie",
    "defend_point",
    "defend_lane",
    "defend_line",
    "block",
    "mark",
    "shoot",
    "pass",
    "receive_pass",
    "position_for_pass",
    "position_for_start",
    "position_for_kick",
    "position_for_penalty",
    "place_ball",
    "chip_pass",
    "receive_chip",
    "position_for_deflection",
    "receive_deflection",
    "one_touch",
    "stop",
    "stand",
    "position",
}


def test_default_vocabularies_hold_what_the_issues_need():
    preds = default_predicate_registry()
    tacs = default_tactic_registry()
    assert set(preds.names()) >= ISSUE_PREDICATES
    assert set(GAME_STATE_PREDICATES) <= set(preds.names())
    assert set(tacs.names()) >= ISSUE_TACTICS
    assert all(s.doc for s in preds) and all(s.doc for s in tacs)
    assert preds["ball_x_gt"].arity == 1 and preds["offense"].arity == 0
    assert tacs["shoot"].active and not tacs["block"].active


def test_bind_checks_names_and_answers():
    reg = PredicateRegistry(
        [PredicateSpec("a"), PredicateSpec("gt", (ParamSpec("x", ArgKind.NUMBER),))]
    )
    ev = reg.bind({"a": lambda: True, "gt": lambda x: x > 1})
    assert ev("a", ()) is True and ev("gt", (2.0,)) is True and ev("gt", (0.0,)) is False
    with pytest.raises(ValueError, match="no implementation for predicates: gt"):
        reg.bind({"a": lambda: True})
    with pytest.raises(ValueError, match="unregistered predicates:\n  gtt; did you mean 'gt'"):
        reg.bind({"a": lambda: True, "gt": lambda x: True, "gtt": lambda: 1})
    partial = reg.bind({"a": lambda: False}, require_all=False)
    with pytest.raises(KeyError):
        partial("gt", (1.0,))


def test_custom_registries_change_what_validates():
    preds = PredicateRegistry([PredicateSpec("always")])
    tacs = TacticRegistry(
        [TacticSpec("kick", (ParamSpec("power", ArgKind.NUMBER, minimum=0),), active=True)]
    )
    play = parse_play(
        "PLAY k\nAPPLICABLE always\nROLE 1\n  kick 3\n", "k.ply", predicates=preds, tactics=tacs
    )
    assert play.role(1).tactics[0].number("power") == 3.0
    with pytest.raises(PlayParseError, match="unknown tactic 'shoot'"):
        parse_play(
            "PLAY k\nAPPLICABLE always\nROLE 1\n  shoot\n", "k.ply", predicates=preds, tactics=tacs
        )


def test_spec_mistakes_are_caught_when_registering():
    with pytest.raises(ValueError, match="required parameter 'b' after an optional one"):
        TacticSpec(
            "t", (ParamSpec("a", ArgKind.NUMBER, optional=True), ParamSpec("b", ArgKind.NUMBER))
        )
    with pytest.raises(ValueError, match="both flags and keyword choices"):
        TacticSpec(
            "t", (ParamSpec("m", ArgKind.KEYWORD, optional=True, choices=("x",)),), flags={"x"}
        )
    with pytest.raises(ValueError, match="needs choices"):
        ParamSpec("m", ArgKind.KEYWORD)
    with pytest.raises(ValueError, match="predicate arguments are numbers"):
        PredicateSpec("p", (ParamSpec("q", ArgKind.POINT),))
    reg = TacticRegistry([TacticSpec("t")])
    with pytest.raises(ValueError, match="already registered"):
        reg.register(TacticSpec("t"))
    reg.register(TacticSpec("t", active=True), replace=True)
    assert reg["t"].active
