"""The play language: the shipped plays, and the typed form of what a play file says."""

from __future__ import annotations

import itertools

import pytest
from strategy_helpers import FakeWorld

from smallsize.strategy import (
    DEFAULT_PLAYBOOK,
    DEFAULT_PLAYS_DIR,
    GAME_STATE_PREDICATES,
    Frame,
    Keyword,
    Number,
    ORoleRef,
    PlayStatus,
    Point,
    Region,
    RoleRef,
    load_play,
    load_playbook,
    load_plays,
    parse_play,
)
from smallsize.strategy.selection import PlaySelector

SHIPPED = sorted(DEFAULT_PLAYS_DIR.glob("*.ply"))


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_every_shipped_play_parses_and_validates(path):
    play = load_play(path)
    assert play.roles and play.roles[0].number == 1
    assert play.applicable
    assert len(play.roles) <= 5  # fits Division B (5 field robots); more come from FILL


def test_default_playbook_lists_every_shipped_play():
    book = load_playbook(DEFAULT_PLAYBOOK)
    plays = load_plays(DEFAULT_PLAYS_DIR)
    assert set(book.names()) == set(plays)
    assert len(book) == len(SHIPPED)
    assert all(e.weight > 0 for e in book)
    assert book.fill and book.oroles


def test_every_game_state_has_a_play_for_any_team_size():
    """Every restart and stoppage, and open play anywhere on the field, has an applicable play
    with 1, 5 (Division B) and 10 (Division A) field robots."""
    book = load_playbook(DEFAULT_PLAYBOOK)
    sel = PlaySelector(book, rng=None)  # rng unused by `applicable`
    xs = (-4.2, -2.5, -0.5, 0.0, 0.5, 2.5, 4.2)
    ys = (-2.8, 0.0, 1.5, 2.8)
    for state, offense, poss, x, y, n in itertools.product(
        GAME_STATE_PREDICATES, (True, False), ("ours", "theirs", "loose"), xs, ys, (1, 5, 10)
    ):
        w = FakeWorld(state=state, offense=offense, possession=poss, ball=(x, y))

        def holds(p, w=w):
            return w(p.name, p.args) != p.negated

        ok = [e.play.name for e in book if sel.applicable(e.play, holds, n)[0]]
        assert ok, (state, offense, poss, x, y, n)


def test_restart_plays_cover_each_restart_by_name():
    book = load_playbook(DEFAULT_PLAYBOOK)
    used = {p.name for play in book.plays for alt in play.applicable for p in alt}
    assert set(GAME_STATE_PREDICATES) <= used


def test_halt_play_stops_every_robot_division_a():
    book = load_playbook(DEFAULT_PLAYBOOK)
    roles = book.roles_for(book.play("Halt"), 10)
    assert len(roles) == 10
    assert {r.tactic(0).name for r in roles} == {"stop"}


PLAY = """\
# a comment line
PLAY Two Attackers, Corner Pass      # name is the rest of the line
APPLICABLE offense in_their_corner
APPLICABLE our_freekick !ball_x_lt{1.5} n_opponents_our_side{2}
DONE aborted !offense
DONE succeeded ball_absy_gt{0.25}
TIMEOUT 15
OROLE 0 most_downfield
ROLE 1
  pass 3 speed=4
  mark 0 shot
ROLE 2
  defend_point {-1.4 0.25} 0 0.7
ROLE 3
  receive_pass {F rect 0.5 -0.2 0.9 0.6}
  shoot aim chip
ROLE 4
  defend_lane {B 0 -0.2} {BS 1.175 -0.2}
"""


def test_parse_full_play():
    play = parse_play(PLAY, "corner.ply")
    assert play.name == "Two Attackers, Corner Pass"
    assert play.file == "corner.ply" and play.line == 2
    assert play.timeout == 15.0
    assert [o.selector for o in play.oroles] == ["most_downfield"]
    assert [r.number for r in play.roles] == [1, 2, 3, 4]
    assert play.n_steps == 2
    assert play.min_roles == 3
    # step 0: role 1 passes (active); step 1: role 1 marks, role 3 shoots (active)
    assert play.active_role(0) == 1 and play.active_role(1) == 3
    assert play.tactic(2, 5).name == "defend_point"  # a short sequence repeats its last tactic


def test_predicates_with_negation_and_arguments():
    play = parse_play(PLAY, "corner.ply")
    a1, a2 = play.applicable
    assert [(p.name, p.negated, p.args) for p in a1] == [
        ("offense", False, ()),
        ("in_their_corner", False, ()),
    ]
    assert [(p.name, p.negated, p.args) for p in a2] == [
        ("our_freekick", False, ()),
        ("ball_x_lt", True, (1.5,)),
        ("n_opponents_our_side", False, (2,)),
    ]
    assert str(a2[1]) == "!ball_x_lt{1.5}"
    d1, d2 = play.done
    assert d1.status is PlayStatus.ABORTED and d1.conditions[0].negated
    assert d2.status is PlayStatus.SUCCEEDED and d2.conditions[0].args == (0.25,)
    assert d2.line == 6


def test_typed_tactic_arguments():
    play = parse_play(PLAY, "corner.ply")
    pass_, mark = play.role(1).tactics
    assert pass_.args == (RoleRef(3),) and pass_.options == (("speed", Number(4.0, True)),)
    assert pass_.line == 10 and pass_.active
    assert mark.args == (ORoleRef(0), Keyword("shot"))
    dp = play.role(2).tactics[0]
    assert dp.args == (Point(-1.4, 0.25), Number(0.0, True), Number(0.7))
    assert dp.number("dmax") == 0.7
    recv, shoot = play.role(3).tactics
    assert recv.args == (Region("rect", (0.5, -0.2, 0.9, 0.6), Frame.FIELD),)
    assert shoot.has_flag("chip") and shoot.get("mode") == Keyword("aim")
    lane = play.role(4).tactics[0]
    assert lane.args == (Point(0, -0.2, Frame.BALL), Point(1.175, -0.2, Frame.BALL, mirror=True))


def test_defaults_fill_unwritten_optional_arguments():
    play = parse_play("PLAY p\nAPPLICABLE offense\nROLE 1\n  shoot\n  defend_point {1 1}\n", "p")
    shoot, dp = play.role(1).tactics
    assert shoot.args == () and shoot.get("mode") == Keyword("aim")
    assert dp.number("dmin") == 0.0 and dp.number("dmax") == 1.0
    assert play.timeout == 25.0  # TIMEOUT left out


def test_point_and_region_resolution():
    hl, hw = 6.0, 4.5  # Division A
    assert Point(0.5, -0.25, Frame.FIELD).resolve((0, 0), hl, hw) == (3.0, -1.125)
    assert Point(0.3, 0.1, Frame.BALL).resolve((1.0, -2.0), hl, hw) == pytest.approx((1.3, -1.9))
    mirrored = Point(0.9, 0.8, Frame.FIELD, mirror=True)
    assert mirrored.resolve((4.0, 3.0), hl, hw) == pytest.approx((5.4, 3.6))
    assert mirrored.resolve((4.0, -3.0), hl, hw) == pytest.approx((5.4, -3.6))
    rect = Region("rect", (0.5, 0.1, 0.9, -0.2), Frame.FIELD, mirror=True)
    assert rect.resolve((0, -1), hl, hw) == pytest.approx((3.0, -0.45, 5.4, 0.9))
    circle = Region("circle", (0.0, 0.0, 0.5), Frame.BALL)
    assert circle.resolve((1.0, 2.0), hl, hw) == (1.0, 2.0, 0.5)


def test_rendered_tactic_parses_back_to_the_same_call():
    play = parse_play(PLAY, "corner.ply")
    calls = [t for r in play.roles for t in r.tactics]
    lines = "\n".join(f"  {c}" for c in calls if not c.role_refs())
    again = parse_play(f"PLAY q\nAPPLICABLE offense\nOROLE 0 goalie\nROLE 1\n{lines}\n", "q")
    originals = [c for c in calls if not c.role_refs()]
    assert all(a.same_call(b) for a, b in zip(again.role(1).tactics, originals, strict=True))


def test_keyword_lines_may_be_indented_and_blank_lines_ignored():
    text = "\n\n  PLAY  spaced name  \n\tAPPLICABLE stop\n\n ROLE 1\n stand  # comment\n"
    play = parse_play(text, "s.ply")
    assert play.name == "spaced name" and play.role(1).tactics[0].name == "stand"
