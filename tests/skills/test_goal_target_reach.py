"""goal_target: an opponent blocks more of the goal the longer the shot takes to pass it."""

import math

import pytest
from skill_world import FIELD, robot, world

from smallsize.skills.ball import BALL_RADIUS, ROBOT_RADIUS
from smallsize.skills.kicking import KickParams, goal_posts, goal_target

SHOOTER = (2.5, 0.4)
KEEPER = (4.3, 0.1)  # a goalie in front of the goal, a little toward the shooter's side
STILL = KickParams(reach_speed=0.0)


def post_gap(gt) -> float:
    """How far the aim point lies from the nearer (shrunk) post (m)."""
    a, b = goal_posts(FIELD)
    return min(abs(gt.point[1] - a[1]), abs(gt.point[1] - b[1]))


def test_a_goalie_that_can_move_pushes_the_aim_toward_the_post():
    w = world(ball=SHOOTER, theirs=[robot(1, KEEPER)])
    moving = goal_target(w, SHOOTER)
    still = goal_target(w, SHOOTER, params=STILL)
    # The open side is the lower one (y < 0); both aims are there.
    assert moving.point[1] < 0.0 and still.point[1] < 0.0
    assert post_gap(moving) < post_gap(still) - 0.05
    assert moving.width < still.width
    # The open edge is tangent to the goalie grown by reach_speed x (d / shot_speed - reaction).
    p = KickParams()
    dx, dy = KEEPER[0] - SHOOTER[0], KEEPER[1] - SHOOTER[1]
    d = math.hypot(dx, dy)
    grown = ROBOT_RADIUS + BALL_RADIUS + p.reach_speed * (d / p.shot_speed - p.reaction)
    assert moving.hi == pytest.approx(math.atan2(dy, dx) - math.asin(grown / d), abs=1e-6)


def test_an_opponent_the_shot_passes_at_once_is_not_grown():
    # 0.25 m away the ball passes it before it reacts (d / shot_speed < reaction).
    near = (SHOOTER[0] + 0.25, SHOOTER[1])
    w = world(ball=SHOOTER, theirs=[robot(1, near)])
    a, b = goal_target(w, SHOOTER), goal_target(w, SHOOTER, params=STILL)
    assert (a.lo, a.hi) == pytest.approx((b.lo, b.hi))


def test_our_own_robots_are_not_grown():
    w = world(ball=SHOOTER, ours=[robot(3, KEEPER)])
    a, b = goal_target(w, SHOOTER), goal_target(w, SHOOTER, params=STILL)
    assert (a.lo, a.hi) == pytest.approx((b.lo, b.hi))
    # ... but they do block: the same spot taken by an opponent blocks more.
    them = goal_target(world(ball=SHOOTER, theirs=[robot(3, KEEPER)]), SHOOTER)
    assert them.width < a.width


def test_an_empty_goal_is_open_from_post_to_post_either_way():
    w = world(ball=SHOOTER)
    a, b = goal_target(w, SHOOTER), goal_target(w, SHOOTER, params=STILL)
    assert (a.lo, a.hi) == pytest.approx((b.lo, b.hi))
    lo_post, hi_post = goal_posts(FIELD)
    assert a.lo == pytest.approx(
        math.atan2(lo_post[1] - SHOOTER[1], lo_post[0] - SHOOTER[0]), abs=1e-6
    )


@pytest.mark.parametrize("shooter", [(1.5, 0.0), (1.5, 0.6)])
def test_a_goal_closed_by_the_grown_goalie_is_still_aimed_past_it(shooter):
    w = world(ball=shooter, theirs=[robot(1, (4.4, 0.0))])
    assert goal_target(w, shooter, params=STILL).width > 0.1  # a real gap beside the goalie
    gt = goal_target(w, shooter)
    assert 0.15 < abs(gt.point[1]) < FIELD.goal_width / 2
