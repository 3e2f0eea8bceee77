"""The default playbook's open-play offense splits at shooting range (2.3 m from their goal, or
3.5 m with a wide gap): inside it we shoot where a gap stays open for the shot, outside it or
in front of a wall of defenders we pass (to one-touch receivers in front of the goal)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from strategy_helpers import FakeWorld

from smallsize.evaluation.predicates import WorldPredicates
from smallsize.geom import FieldGeometry
from smallsize.strategy import DEFAULT_PLAYBOOK, load_playbook
from smallsize.strategy.selection import PlaySelector
from smallsize.world.game_state import GameState, Phase
from smallsize.world.state import BallState, RobotState, WorldState

NEAR = [(3.0, 0.5), (2.4, 0.0), (4.0, -1.2), (2.5, 1.0)]  # all within 2.3 m of (4.5, 0)
FAR = [(0.8, 0.0), (0.0, 0.5), (0.5, 1.0), (0.9, -1.2)]  # beyond 3.5 m, not in a corner
OFFENSE = ("Offense Shoot", "Offense One Touch", "Offense Pass", "Offense Long Shot")


@pytest.fixture(scope="module")
def book():
    return load_playbook(DEFAULT_PLAYBOOK)


def applicable(book, holds, n=5) -> set[str]:
    sel = PlaySelector(book, rng=None)  # rng unused by `applicable`
    return {e.play.name for e in book if sel.applicable(e.play, holds, n)[0]}


def fake_holds(ball):
    w = FakeWorld(state="normal_play", offense=True, possession="ours", ball=ball)

    def holds(p):
        return w(p.name, p.args) != p.negated

    return holds


def real_holds(ball, theirs=()):
    """The evaluation layer's own predicates: our robot on the ball, in open play."""
    field = FieldGeometry.division_b()
    me = RobotState(1, np.array([ball[0] - 0.1, ball[1]]), 0.0, np.zeros(2), 0.0)
    b = BallState(np.array([ball[0], ball[1], field.ball_radius]), np.zeros(3))
    them = tuple(
        RobotState(10 + k, np.array(p, float), math.pi, np.zeros(2), 0.0)
        for k, p in enumerate(theirs)
    )
    w = WorldState(t=0.0, field=field, ball=b, ours=(me,), theirs=them)
    g = GameState(Phase.RUNNING, None, 0, 0, 0, True, None, None, None, None, None)
    wp = WorldPredicates()
    wp.update(w, g)
    assert wp.holds("offense") and wp.holds("normal_play")
    ev = wp.evaluator()

    def holds(p):
        return ev(p.name, p.args) != p.negated

    return holds


@pytest.mark.parametrize("make_holds", [fake_holds, real_holds], ids=["fake", "real"])
@pytest.mark.parametrize("ball", NEAR)
def test_within_shooting_range_we_shoot_and_do_not_pass(book, make_holds, ball):
    assert math.hypot(4.5 - ball[0], ball[1]) < 2.3
    ok = applicable(book, make_holds(ball))
    assert "Offense Shoot" in ok
    assert "Offense One Touch" not in ok
    assert ok & set(OFFENSE) == {"Offense Shoot"}


@pytest.mark.parametrize("make_holds", [fake_holds, real_holds], ids=["fake", "real"])
@pytest.mark.parametrize("ball", FAR)
def test_out_of_shooting_range_we_pass_to_one_touch_receivers_not_shoot(book, make_holds, ball):
    assert math.hypot(4.5 - ball[0], ball[1]) > 2.3
    ok = applicable(book, make_holds(ball))
    assert "Offense One Touch" in ok
    assert "Offense Shoot" not in ok
    assert {"Offense Pass", "Offense Long Shot"} <= ok


def test_the_long_shot_is_the_least_likely_offense(book):
    """It is what is left when no pass is on: the passing plays are chosen far more often."""
    weights = {e.play.name: e.weight for e in book}
    assert weights["Offense Long Shot"] < min(weights["Offense Pass"], weights["Offense One Touch"])


# The `wall` baseline: a goalie on the line and three defenders 1.3 m out in front of it.
WALL = [(4.4, 0.0), (3.2, -0.25), (3.2, 0.0), (3.2, 0.25)]


@pytest.mark.parametrize("ball", [(2.4, 0.0), (2.6, 0.3)])
def test_in_front_of_a_wall_of_defenders_we_pass_instead_of_shooting(book, ball):
    ok = applicable(book, real_holds(ball, theirs=WALL))
    assert "Offense Shoot" not in ok
    assert {"Offense One Touch", "Offense Pass"} <= ok


def test_a_wide_open_goal_is_shot_at_from_3_m(book):
    ok = applicable(book, real_holds((1.6, -0.6), theirs=[(4.4, 0.4)]))
    assert "Offense Shoot" in ok
