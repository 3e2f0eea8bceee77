"""Intercept: a slow ball rolling onto the face is received; `earliest` meets the ball first."""

import math

import numpy as np
import pytest
from skill_world import FIELD, ctx, robot, world

from smallsize.perception.trajectory import BallTrajectory
from smallsize.skills.ball import ball_view
from smallsize.skills.intercept import Intercept, InterceptParams, InterceptState, plan_intercept
from smallsize.skills.kick_ball import KickBallParams

S = InterceptState


def rolling(pos, vel, t0=0.0):
    return BallTrajectory.flat(t0, np.array(pos, float), np.array(vel, float), FIELD.ball_model)


def step(s, ball, vel, rob, t=0.0):
    w = world(ball=ball, ball_vel=vel, ours=[rob], t=t)
    return s.step(ctx(w), rob, ball_view(w), rolling(ball, vel, t))


# ----- a slow ball still coming ------------------------------------------------------------


@pytest.mark.parametrize(
    "ball,vel",
    [
        ((0.6, 0.0), (0.4, 0.0)),  # straight onto the face, slower than slow_ball
        ((0.5, 0.1), (0.5, 0.0)),  # a little off-centre
    ],
)
def test_a_slow_ball_rolling_onto_the_face_is_received_not_secured(ball, vel):
    me = robot(0, (1.0, 0.0), math.pi)  # facing the ball, 0.4-0.5 m away
    s = Intercept()
    assert math.hypot(*vel) < s.params.slow_ball
    assert math.dist(ball, me.pos) < s.params.near_ball
    out = step(s, ball, vel, me)
    assert s.state in (S.MOVE, S.WAIT)
    assert s.plan is not None and out.pos == pytest.approx(tuple(s.plan.robot_point))
    # A frame later, still on its way: still received.
    b2 = (ball[0] + 0.05, ball[1])
    step(s, b2, (vel[0] - 0.01, 0.0), me, t=1 / 60)
    assert s.state in (S.MOVE, S.WAIT)


def test_a_slow_ball_that_stops_short_or_rolls_away_is_still_secured():
    me = robot(0, (1.0, 0.0), math.pi)
    s = Intercept()
    step(s, (0.5, 0.0), (0.3, 0.0), me)  # stops about 0.13 m short of the face
    assert s.state == S.SECURE
    s = Intercept()
    step(s, (1.3, 0.0), (0.3, 0.0), robot(0, (1.0, 0.0), 0.0))  # rolling away from us
    assert s.state == S.SECURE


# ----- the earliest reachable point --------------------------------------------------------


def spare(plan) -> float:
    """Time to spare at the meeting point (s)."""
    return plan.t_ball - plan.t_robot - InterceptParams().slack


def test_earliest_picks_the_first_reachable_point_not_the_nearest():
    traj = rolling((0.0, 0.0), (2.0, 0.0))
    me = robot(0, (2.5, 0.3), math.pi)  # beside the path, within `sidestep`
    near = plan_intercept(traj, me, 0.0, InterceptParams())
    first = plan_intercept(traj, me, 0.0, InterceptParams(earliest=True))
    assert near is not None and first is not None
    # Default: step onto the path beside the robot, with plenty of time to spare.
    assert near.ball_point[0] == pytest.approx(2.5 - 0.1, abs=0.12) and spare(near) > 0.3
    # Earliest: run toward the ball and meet it sooner, just in time.
    assert first.t_ball < near.t_ball - 0.15
    assert first.ball_point[0] < near.ball_point[0] - 0.2
    assert 0.0 <= spare(first) < 0.1
    assert math.hypot(*(first.ball_point - traj.position(first.t_ball)[:2])) < 1e-9


def test_earliest_changes_nothing_for_a_robot_far_from_the_path():
    traj = rolling((0.0, 0.0), (2.0, 0.0))
    me = robot(0, (1.5, 1.5), 0.0)
    a = plan_intercept(traj, me, 0.0, InterceptParams())
    b = plan_intercept(traj, me, 0.0, InterceptParams(earliest=True))
    assert a.t_ball == b.t_ball and np.allclose(a.robot_point, b.robot_point)


def test_kick_ball_meets_the_ball_as_early_as_possible():
    assert KickBallParams().intercept.earliest
    assert not InterceptParams().earliest  # receivers keep stepping onto the path
