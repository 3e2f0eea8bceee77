"""OROLE selectors: each picks the opponent its definition names, all different, in number order."""

from __future__ import annotations

import json
import logging

import numpy as np
import pytest

from smallsize.evaluation.opponent_roles import (
    ORoleParams,
    assign_opponent_roles,
    their_goalie_id,
)
from smallsize.geom import FieldGeometry
from smallsize.strategy import ORole
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import BallState, RobotState, WorldState

FIELD = FieldGeometry.division_b()  # our goal at x = -4.5, theirs at +4.5; area 1.0 x 2.0 m


def bot(rid: int, x: float, y: float) -> RobotState:
    return RobotState(rid, np.array([x, y]), 0.0, np.zeros(2), 0.0)


def world(ball=(0.0, 0.0), ours=(), theirs=()) -> WorldState:
    b = BallState(np.array([ball[0], ball[1], 0.0215]), np.zeros(3))
    return WorldState(t=0.0, field=FIELD, ball=b, ours=tuple(ours), theirs=tuple(theirs))


def game(our_goalie=None, their_goalie=None) -> GameState:
    return GameState(Phase.RUNNING, None, 0, 0, 0, True, None, None, None, our_goalie, their_goalie)


def pick(w, oroles, g=None, **kw) -> dict[int, int]:
    return assign_opponent_roles(w, g if g is not None else game(), oroles, **kw).robots


# A typical defensive picture: their goalie at home, attackers spread in our half.
THEIRS = [
    bot(0, 4.2, 0.1),  # their goalie, in their defense area
    bot(1, -3.0, 1.5),  # deep, wide
    bot(2, -2.0, -0.2),  # central, in front of our goal
    bot(3, 0.5, 1.0),  # midfield
    bot(4, 2.5, -1.0),  # their half
]


def test_most_downfield_takes_their_deepest_attackers_in_number_order():
    got = pick(world(theirs=THEIRS), [(2, "most_downfield"), (1, "most_downfield")])
    assert got == {1: 1, 2: 2}


def test_most_upfield_leaves_their_goalie_out():
    assert pick(world(theirs=THEIRS), [(1, "most_upfield")], game(their_goalie=0)) == {1: 4}
    # Without the referee's word their goalie is still found in their defense area.
    assert pick(world(theirs=THEIRS), [(1, "most_upfield")]) == {1: 4}


def test_closest_to_ball():
    got = pick(world(ball=(0.3, 0.8), theirs=THEIRS), [(1, "closest_to_ball")])
    assert got == {1: 3}


def test_closest_to_shot_is_on_the_ball_goal_line_and_not_the_shooter():
    theirs = [bot(1, 1.0, 2.0), bot(2, -1.0, 1.0), bot(3, -2.0, -2.0), bot(5, 0.1, 2.0)]
    # Ball at (0, 2): the line to our goal centre passes near robot 2; robot 5 is the shooter.
    got = pick(world(ball=(0.0, 2.0), theirs=theirs), [(1, "closest_to_shot")])
    assert got == {1: 2}
    # With only the shooter left, it is still named.
    got = pick(world(ball=(0.0, 2.0), theirs=[bot(5, 0.1, 2.0)]), [(1, "closest_to_shot")])
    assert got == {1: 5}


def test_best_shot_is_the_widest_free_angle_at_our_goal():
    theirs = [bot(1, -3.0, 0.0), bot(2, -3.0, 2.0), bot(3, 0.0, 0.0)]
    # Robot 1 is straight in front of our goal, but a wall of our robots blocks it.
    wall = [bot(10 + i, -3.5, -0.3 + 0.15 * i) for i in range(5)]
    w = world(theirs=theirs, ours=wall)
    assert pick(w, [(1, "best_shot")]) == {1: 2}
    # Without the wall robot 1 has by far the widest view.
    assert pick(world(theirs=theirs), [(1, "best_shot")]) == {1: 1}


def test_best_shot_ignores_our_goalie_as_a_blocker():
    theirs = [bot(1, -3.0, 0.0), bot(2, -2.5, 2.0)]
    keeper = bot(0, -4.3, 0.0)
    w = world(theirs=theirs, ours=[keeper])
    assert pick(w, [(1, "best_shot")], game(our_goalie=0)) == {1: 1}


def test_best_pass_skips_the_passer_and_needs_an_open_lane_and_a_shot():
    ball = (0.0, 0.0)
    passer = bot(1, 0.15, 0.0)
    near_blocked = bot(2, -1.0, 0.0)  # nearest receiver, but our robot stands in the lane
    far_open = bot(3, -2.5, 1.0)  # open lane and a good shot
    behind = bot(4, 2.0, 2.5)  # open lane, but far from our goal: little angle
    w = world(ball=ball, theirs=[passer, near_blocked, far_open, behind], ours=[bot(9, -0.5, 0.0)])
    assert pick(w, [(1, "best_pass")]) == {1: 3}
    # Clear the lane: the nearer receiver with a shot wins.
    w = world(ball=ball, theirs=[passer, near_blocked, far_open, behind], ours=[bot(9, 2, -2)])
    assert pick(w, [(1, "best_pass")]) == {1: 2}


def test_goalie_selector_prefers_the_referee_then_the_deepest_in_their_area():
    w = world(theirs=THEIRS)
    assert pick(w, [(1, "goalie")], game(their_goalie=3)) == {1: 3}
    assert pick(w, [(1, "goalie")]) == {1: 0}
    # A referee id that is not on the field falls back to the defense area.
    assert pick(w, [(1, "goalie")], game(their_goalie=9)) == {1: 0}
    two = [bot(0, 3.8, 0.0), bot(6, 4.3, 0.5), bot(1, 0.0, 0.0)]
    assert their_goalie_id(world(theirs=two), game()) == 6
    res = assign_opponent_roles(world(theirs=[bot(1, 0, 0)]), game(), [(1, "goalie")])
    assert res.robots == {} and res.unassigned == (1,) and res.their_goalie is None


def test_every_role_gets_a_different_opponent_and_extra_roles_stay_unassigned():
    oroles = [
        (n, s)
        for n, s in enumerate(
            [
                "most_downfield",
                "best_shot",
                "closest_to_ball",
                "best_pass",
                "goalie",
                "most_upfield",
            ],
            start=1,
        )
    ]
    res = assign_opponent_roles(world(ball=(0.4, 0.9), theirs=THEIRS), game(), oroles)
    assert len(set(res.robots.values())) == len(res.robots) == 5
    assert res.robots[5] == 0  # the goalie
    assert res.unassigned == (6,)


def test_their_goalie_is_used_only_when_nobody_else_is_left():
    w = world(theirs=[bot(0, 4.2, 0.0), bot(1, -1.0, 0.0)])
    got = pick(w, [(1, "most_downfield"), (2, "most_downfield")], game(their_goalie=0))
    assert got == {1: 1, 2: 0}


def test_orole_objects_and_pairs_give_the_same_answer_deterministically():
    objs = [ORole(3, "best_shot", 1), ORole(1, "most_downfield", 2), ORole(2, "closest_to_ball", 3)]
    pairs = [(1, "most_downfield"), (2, "closest_to_ball"), (3, "best_shot")]
    w = world(ball=(-1.0, 0.5), theirs=THEIRS)
    a = assign_opponent_roles(w, game(), objs)
    b = assign_opponent_roles(w, game(), pairs)
    c = assign_opponent_roles(w, game(), list(reversed(pairs)))
    assert a.robots == b.robots == c.robots
    json.dumps(a.debug)


def test_ties_go_to_the_lower_id():
    w = world(theirs=[bot(5, -1.0, 1.0), bot(2, -1.0, -1.0)])
    assert pick(w, [(1, "most_downfield")]) == {1: 2}


def test_previous_holder_keeps_the_role_within_the_margin():
    # Robot 2 is 0.05 m deeper than robot 1: a tie within the 0.1 m margin.
    w = world(theirs=[bot(1, -2.0, 1.0), bot(2, -2.05, -1.0)])
    assert pick(w, [(1, "most_downfield")]) == {1: 2}
    assert pick(w, [(1, "most_downfield")], previous={1: 1}) == {1: 1}
    w = world(theirs=[bot(1, -2.0, 1.0), bot(2, -2.3, -1.0)])  # clearly deeper now
    assert pick(w, [(1, "most_downfield")], previous={1: 1}) == {1: 2}
    p = ORoleParams(keep_margin_m=0.0)
    w = world(theirs=[bot(1, -2.0, 1.0), bot(2, -2.05, -1.0)])
    assert pick(w, [(1, "most_downfield")], previous={1: 1}, params=p) == {1: 2}


def test_unknown_selector_and_repeated_number_are_logged_not_raised(caplog):
    with caplog.at_level(logging.WARNING):
        res = assign_opponent_roles(
            world(theirs=THEIRS), game(), [(1, "bestshot"), (2, "best_shot"), (2, "goalie")]
        )
    assert 1 in res.unassigned and 2 in res.robots and res.robots[2] != 0
    assert "bestshot" in caplog.text and "twice" in caplog.text


def test_no_opponents():
    res = assign_opponent_roles(world(), game(), [(1, "best_shot"), (2, "goalie")])
    assert res.robots == {} and res.unassigned == (1, 2)


@pytest.mark.parametrize(
    "selector",
    [
        "best_shot",
        "most_downfield",
        "most_upfield",
        "closest_to_ball",
        "closest_to_shot",
        "best_pass",
        "goalie",
    ],
)
def test_every_selector_picks_someone_in_a_full_picture(selector):
    rng = np.random.default_rng(1)
    theirs = [bot(0, 4.2, 0.0)] + [bot(i, *rng.uniform((-4, -2.8), (4, 2.8))) for i in range(1, 6)]
    ours = [bot(i, *rng.uniform((-4, -2.8), (4, 2.8))) for i in range(6)]
    res = assign_opponent_roles(
        world(ball=(0.5, 0.5), theirs=theirs, ours=ours), game(), [(1, selector)]
    )
    assert 1 in res.robots
