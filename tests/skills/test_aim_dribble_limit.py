"""AimKick: a ball dribbled too far while aiming is kicked at once (the 1 m dribbling rule)."""

import pytest
from skill_world import ctx, on_face_pose, robot, world

from smallsize.skills.aim_kick import AimKick, AimKickParams, AimKickState
from smallsize.skills.ball import ball_view

S = AimKickState
LIMIT = AimKickParams().dribble_limit


def aim(s, ball, heading=0.5, may_kick=False, t=0.0):
    """One frame with the ball on the face, aimed well off the target [-0.1, 0.1]."""
    r = robot(0, on_face_pose(ball, heading), heading)
    w = world(ball=ball, ours=[r], t=t)
    return s.step(ctx(w), r, ball_view(w), -0.1, 0.1, kick_speed=5.0, may_kick=may_kick)


def test_the_limit_is_inside_the_rules_one_metre():
    assert 0.0 < LIMIT < 1.0


def test_dribbled_past_the_limit_the_ball_is_kicked_even_when_told_to_wait():
    s = AimKick()
    aim(s, (0.0, 0.0))
    assert s.state == S.TURN
    aim(s, (LIMIT - 0.1, 0.0), t=0.5)  # dribbling along, still under the limit
    assert s.state == S.TURN
    out = aim(s, (LIMIT + 0.05, 0.0), t=1.0)
    assert s.state == S.KICK
    assert out.kick_speed == pytest.approx(5.0) and out.dribbler_rpm == 0


def test_the_distance_counts_from_where_aiming_began_in_any_direction():
    s = AimKick()
    aim(s, (1.0, 1.0))
    aim(s, (1.0 - 0.55, 1.0 - 0.55), t=0.5)  # 0.78 m diagonally, back toward our goal
    assert s.state == S.KICK


def test_a_reset_starts_the_count_again():
    s = AimKick()
    aim(s, (0.0, 0.0))
    s.reset(0.5, "new aim")
    aim(s, (LIMIT + 0.05, 0.0), t=0.5)  # far from the old start, but aiming just began here
    assert s.state == S.TURN
    aim(s, (LIMIT + 0.3, 0.0), t=1.0)
    assert s.state == S.TURN


def test_without_dribbling_may_kick_false_still_holds_the_kick():
    s = AimKick()
    for k in range(5):
        aim(s, (0.0, 0.0), heading=0.0, t=0.1 * k)  # aimed at the centre, but told to wait
    assert s.state == S.TURN
