"""Goalie.clear_direction: a clearance from our area does not go out over our touch line."""

import math

import pytest
from ball_helpers import FIELD, ctx, robot, world

from smallsize.tactics.goalie import Goalie, GoalieParams

GOALIE = 0


def direction(ball, theirs=(), params=None):
    w = world(ball=ball, ours=[robot(GOALIE, (-4.3, 0.0))], theirs=[robot(5, p) for p in theirs])
    return Goalie(params).clear_direction(ctx(w, goalie=GOALIE), GOALIE)


def out_x(ball, d) -> float:
    """Where the ray from the ball along d meets |y| = half_width (inf: never)."""
    if abs(d[1]) < 1e-9:
        return math.inf
    t = (FIELD.half_width - math.copysign(1.0, d[1]) * ball[1]) / abs(d[1])
    return ball[0] + t * d[0]


CASES = [
    ((-4.0, 0.9), ()),  # near the corner of our area, left
    ((-4.0, -0.9), ()),  # ... and right
    ((-4.3, 0.6), ()),  # deep, beside the goal mouth
    ((-4.0, 0.9), ((-3.0, 1.35),)),  # an opponent in the straight-upfield lane
    ((-4.0, -0.9), ((-3.0, -1.35),)),
]


@pytest.mark.parametrize("ball,theirs", CASES)
def test_the_clearance_does_not_leave_over_our_touch_line(ball, theirs):
    assert FIELD.in_defense_area(ball, True, 0.0)
    d = direction(ball, theirs)
    assert d[0] > 0.0  # upfield
    assert out_x(ball, d) >= GoalieParams().clear_out_x


@pytest.mark.parametrize("ball,theirs", CASES)
def test_without_the_rule_these_clearances_would_go_out_in_our_half(ball, theirs):
    """The cases above are ones where the old scoring (no touch-line term) went out short."""
    d = direction(ball, theirs, GoalieParams(clear_out_x=-100.0))
    assert out_x(ball, d) < 0.0


def test_the_touch_line_rule_moves_with_clear_out_x():
    ball = (-4.0, 0.9)
    d = direction(ball, params=GoalieParams(clear_out_x=2.0))
    assert out_x(ball, d) >= 2.0
