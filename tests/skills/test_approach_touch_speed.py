"""Approach TOUCH: gentle relative to the ball, so a ball rolling away is caught up with."""

import math

import pytest
from skill_world import behind, ctx, robot, world

from smallsize.skills.approach import Approach, ApproachParams, ApproachState
from smallsize.skills.ball import ball_view

BALL = (1.0, 0.0)
TOUCH_SPEED = ApproachParams().touch_speed


def touch(ball_vel, aim=0.0, max_speed=None):
    """One frame from lined up behind the ball: the skill is in TOUCH; its intent."""
    me = robot(0, behind(BALL, aim, 0.25), aim)
    w = world(ball=BALL, ball_vel=ball_vel, ours=[me])
    s = Approach()
    out = s.step(ctx(w), me, ball_view(w), aim, max_speed=max_speed)
    assert s.state == ApproachState.TOUCH
    return out


def test_a_resting_ball_is_touched_at_touch_speed():
    assert touch((0.0, 0.0)).max_speed == pytest.approx(TOUCH_SPEED)


@pytest.mark.parametrize("speed", [0.2, 0.5])
def test_a_ball_rolling_away_along_the_aim_adds_its_speed(speed):
    assert touch((speed, 0.0)).max_speed == pytest.approx(TOUCH_SPEED + speed)


def test_only_the_part_along_the_aim_counts():
    aim = math.radians(30.0)
    v = (0.4, 0.0)  # 30 degrees off the aim
    out = touch(v, aim=aim)
    assert out.max_speed == pytest.approx(TOUCH_SPEED + 0.4 * math.cos(aim))


def test_a_ball_rolling_toward_the_robot_does_not_slow_the_touch():
    assert touch((-0.2, 0.0)).max_speed == pytest.approx(TOUCH_SPEED)


def test_the_callers_max_speed_still_caps_it():
    assert touch((0.5, 0.0), max_speed=1.0).max_speed == pytest.approx(1.0)
    assert touch((0.0, 0.0), max_speed=1.0).max_speed == pytest.approx(TOUCH_SPEED)
