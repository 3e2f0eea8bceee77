"""Clear: a shot near their goal with the goal open, otherwise a clearance that stays in."""

import math

import numpy as np
import pytest
from ball_helpers import FIELD, ctx, robot, world

from smallsize.skills.kicking import goal_posts, in_field_speed, kick_speed_for
from smallsize.tactics.clear import Clear, ClearParams

KEEPER = (4.35, -0.3)  # their goalie off-centre: the upper part of the goal is open


def situation(ball, theirs=(KEEPER,)):
    me = robot(0, (ball[0] - 0.2, ball[1]), 0.0)
    w = world(ball=ball, ours=[me], theirs=[robot(i + 1, p) for i, p in enumerate(theirs)])
    return ctx(w), me


def choose(ball, theirs=(KEEPER,)):
    c, me = situation(ball, theirs)
    return Clear().choose(c, me, np.array(ball, float))


def request_of(ball, theirs=(KEEPER,)):
    """The KickRequest Clear.step hands to its kick skill (and the choice behind it)."""
    c, me = situation(ball, theirs)
    clear = Clear()
    seen = []
    inner = clear.kicker.step

    def spy(ctx_, robot_, ball_, traj, req, **kw):
        seen.append(req)
        return inner(ctx_, robot_, ball_, traj, req, **kw)

    clear.kicker.step = spy
    clear.step(c, me)
    return seen[-1], clear.choice, me


def goal_line_y(ball, angle):
    """Where a ray from the ball at `angle` crosses their goal line."""
    return ball[1] + (FIELD.half_length - ball[0]) * math.tan(angle)


@pytest.mark.parametrize("ball", [(2.5, 0.3), (3.0, 1.0), (1.2, 0.0)])
def test_near_their_goal_with_the_goal_open_the_clearance_is_a_shot(ball):
    assert math.hypot(FIELD.half_length - ball[0], ball[1]) < ClearParams().shot_range
    choice = choose(ball)
    assert choice.shot is not None and not choice.chip
    lo, hi = choice.shot
    assert hi - lo >= ClearParams().shot_width
    assert lo <= choice.angle <= hi
    a, b = goal_posts(FIELD)
    for edge in (lo, choice.angle, hi):  # the whole free angle is on target
        assert a[1] - 1e-6 <= goal_line_y(ball, edge) <= b[1] + 1e-6
    # ... and it is clear of the goalie (grown circle): the aim misses its side of the goal.
    assert goal_line_y(ball, choice.angle) > KEEPER[1] + 0.2


def test_a_shot_is_kicked_at_shot_speed_into_the_free_angle():
    req, choice, me = request_of((2.5, 0.3))
    assert choice.shot is not None
    assert (req.lo, req.hi) == pytest.approx(choice.shot)
    assert req.kick_speed == pytest.approx(kick_speed_for(ClearParams().kick.shot_speed, me))
    assert req.kick_angle_deg == 0.0


@pytest.mark.parametrize("ball", [(0.9, 0.0), (-1.0, 0.0), (-2.5, 1.5)])
def test_far_from_their_goal_there_is_no_shot_even_with_the_goal_open(ball):
    assert math.hypot(FIELD.half_length - ball[0], ball[1]) > ClearParams().shot_range
    choice = choose(ball, theirs=())
    assert choice.shot is None


def test_a_goal_shut_by_the_goalie_is_not_shot_at():
    # A centred goalie 2 m away covers the goal once it may move while the ball travels.
    choice = choose((2.5, 0.0), theirs=((4.3, 0.0),))
    assert choice.shot is None


def test_a_clearance_from_our_corner_along_the_touch_line_stays_in_the_field():
    ball = (-3.0, -2.6)
    req, choice, me = request_of(ball, theirs=())
    assert choice.shot is None and not choice.chip
    assert abs(choice.angle) < math.radians(20.0)  # upfield along the touch line
    expected = in_field_speed(FIELD, ball, choice.angle, ClearParams().flat_speed, 0.5)
    assert req.kick_speed == pytest.approx(kick_speed_for(expected, me))
    assert req.kick_speed < ClearParams().flat_speed - 1.0
