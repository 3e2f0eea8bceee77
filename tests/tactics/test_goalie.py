"""Goalie unit tests on constructed worlds: cover, intercept, clear, penalty, odd inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from tactic_helpers import FIELD_A, FIELD_B, R, build, ctx, game, world

from smallsize.perception.trajectory import BallTrajectory
from smallsize.tactics._geometry import shot_target
from smallsize.tactics.base import Status
from smallsize.tactics.goalie import Goalie, GoalieState
from smallsize.world.game_state import Phase

HL = FIELD_B.half_length
GW = FIELD_B.goal_width / 2


def bisector_offset(p, ball, f=FIELD_B) -> float:
    """Distance of p from the bisector line of the angle the ball sees of our goal."""
    g = shot_target(f, ball)
    d = np.asarray(ball) - g
    d = d / np.linalg.norm(d)
    rel = np.asarray(p) - g
    return abs(rel[0] * d[1] - rel[1] * d[0])


@pytest.mark.parametrize("ball", [(1.0, 0.0), (-2.0, 1.5), (-3.0, -2.0), (-4.0, 1.3), (3.0, -2.5)])
def test_cover_stands_on_the_bisector_in_front_of_the_goal_facing_the_ball(ball):
    w = world(ball=ball, ours=[(0, HL - 1, 0)])
    g = build("goalie")
    it = g.step(ctx(w), w.our_robot(0))
    assert g.state is GoalieState.COVER
    p = np.array(it.pos)
    assert bisector_offset(p, ball) < 0.03 or p[0] <= -HL + R + 0.021  # clamped at the line
    assert -HL + R <= p[0] <= -HL + FIELD_B.penalty_area_depth
    assert abs(p[1]) <= GW + R
    assert (
        abs(math.remainder(it.heading - math.atan2(ball[1] - p[1], ball[0] - p[0]), 2 * math.pi))
        < 1e-6
    )
    assert it.allow_own_defense_area


def test_cover_depth_scales_with_the_defense_area():
    for f in (FIELD_A, FIELD_B):
        w = world(ball=(0.0, 0.0), ours=[(0, -1.0, 0)], field=f)
        it = Goalie().step(ctx(w), w.our_robot(0))
        assert it.pos[0] == pytest.approx(-f.half_length + 0.3 * f.penalty_area_depth, abs=1e-6)
        assert it.pos[1] == pytest.approx(0.0, abs=1e-6)


def _shot_world(speed=4.0, dist=3.0, angle=20.0, corner=1.0, goalie=(-HL + 0.3, 0.0)):
    a = math.radians(angle)
    ball = np.array([-HL + dist * math.cos(a), dist * math.sin(a)])
    aim = np.array([-HL, corner * (GW - 0.05)])
    v = speed * (aim - ball) / np.linalg.norm(aim - ball)
    return world(ball=ball, ball_vel=v, ours=[(0, *goalie)]), ball, v


@pytest.mark.parametrize("angle,corner", [(0, 1), (0, -1), (30, 1), (-45, 1), (45, -1)])
def test_shot_at_a_corner_sends_the_goalie_onto_the_ball_track(angle, corner):
    w, ball, v = _shot_world(angle=angle, corner=corner)
    g = Goalie()
    it = g.step(ctx(w), w.our_robot(0))
    assert g.state is GoalieState.INTERCEPT
    p = np.array(it.pos)
    u = v / np.linalg.norm(v)
    off = abs((p - ball)[0] * u[1] - (p - ball)[1] * u[0])
    assert off < 0.01  # on the track
    assert (p - ball) @ u > 0  # ahead of the ball
    assert p[0] >= -HL + R  # in front of the goal line
    assert FIELD_B.our_defense_area.contains(p, 0.2)


def test_balls_not_on_target_are_not_shots():
    cases = [
        ((-2.0, 0.0), (-3.0, 2.0)),  # wide of the post
        ((-2.0, 0.0), (3.0, 0.0)),  # moving away
        ((-2.0, 0.0), (-0.2, 0.0)),  # too slow to be a shot
        ((0.0, 0.0), (-0.8, 0.0)),  # stops long before the goal
    ]
    for ball, vel in cases:
        w = world(ball=ball, ball_vel=vel, ours=[(0, -HL + 0.3, 0)])
        g = Goalie()
        g.step(ctx(w), w.our_robot(0))
        assert g.state is GoalieState.COVER, (ball, vel)


def test_the_perception_trajectory_is_preferred_over_the_velocity():
    # The ball's velocity says "at rest", the trajectory says "heading for the far post".
    ball = np.array([-2.0, -1.0])
    vel = np.array([-2.5, 1.4]) * 1.6
    traj = BallTrajectory.flat(10.0, ball, vel, FIELD_B.ball_model, sliding=True)
    w = world(ball=ball, ball_vel=(0, 0), ours=[(0, -HL + 0.3, 0)])
    w = type(w)(**{**w.__dict__, "ball_trajectory": traj})
    g = Goalie()
    it = g.step(ctx(w), w.our_robot(0))
    assert g.state is GoalieState.INTERCEPT
    u = vel / np.linalg.norm(vel)
    rel = np.array(it.pos) - ball
    assert abs(rel[0] * u[1] - rel[1] * u[0]) < 0.01


def test_slow_ball_in_the_area_is_cleared_upfield_away_from_opponents():
    ball = (-3.9, 0.2)
    # An opponent straight upfield of the ball: the clear must go round it.
    w = world(ball=ball, ours=[(0, -4.3, 0.0)], theirs=[(1, -2.8, 0.2)])
    g = Goalie()
    it = g.step(ctx(w), w.our_robot(0))
    assert g.state is GoalieState.CLEAR_APPROACH
    d = np.array(ball) - np.array(it.pos)  # from the spot behind the ball through the ball
    d /= np.linalg.norm(d)
    assert d[0] > math.cos(math.radians(71))  # upfield
    opp_dir = np.array([1.1, 0.0]) / 1.1
    assert math.degrees(math.acos(d @ opp_dir)) > 8  # not at the opponent
    assert it.kick_speed == 0.0 and it.avoid_ball
    assert abs(math.remainder(it.heading - math.atan2(d[1], d[0]), 2 * math.pi)) < 1e-6


def test_clear_kicks_once_lined_up_and_the_kick_is_legal():
    ball = np.array([-3.9, 0.2])
    w = world(ball=ball, ours=[(0, -4.3, 0.0)])
    g = Goalie()
    it = g.step(ctx(w), w.our_robot(0))
    spot = np.array(it.pos)
    w2 = world(ball=ball, ours=[(0, *spot)])
    lined = type(w2.ours[0])(0, spot, it.heading, np.zeros(2), 0.0)
    w2 = type(w2)(**{**w2.__dict__, "ours": (lined,)})
    it2 = g.step(ctx(w2), lined)
    assert g.state is GoalieState.CLEAR_KICK
    assert 0 < it2.kick_speed <= 6.5
    assert np.linalg.norm(np.array(it2.pos) - ball) < 0.1  # drives through the ball


def test_no_clear_and_ball_distance_kept_in_stop():
    ball = (-3.9, 0.2)
    w = world(ball=ball, ours=[(0, -4.3, 0.0)])
    g = Goalie()
    it = g.step(ctx(w, game(Phase.STOP)), w.our_robot(0))
    assert g.state is GoalieState.COVER
    assert np.linalg.norm(np.array(it.pos) - ball) >= 0.5 + R


def test_their_penalty_puts_the_goalie_on_the_goal_line_between_the_posts():
    mark = FIELD_B.penalty_mark(True)
    for phase in (Phase.PENALTY_PREPARE, Phase.PENALTY):
        w = world(ball=(mark[0], 0.3), ours=[(0, -3.8, 0.5)])
        g = Goalie()
        it = g.step(ctx(w, game(phase, ours=False)), w.our_robot(0))
        assert g.state is GoalieState.PENALTY_LINE
        assert it.pos[0] - R <= -HL + 0.005  # its edge touches the goal line
        assert abs(it.pos[1]) <= GW - R + 1e-9


def test_penalty_shot_is_intercepted():
    w, _, _ = _shot_world(speed=5.0, dist=FIELD_B.goal_center_to_penalty_mark, angle=0)
    g = Goalie()
    g.step(ctx(w, game(Phase.PENALTY, ours=False)), w.our_robot(0))
    assert g.state is GoalieState.INTERCEPT


@pytest.mark.parametrize(
    "ball,vel",
    [
        ((-4.6, 0.1), (0.0, 0.0)),  # inside our goal
        ((-4.6, 0.1), (-1.0, 0.3)),
        ((-4.5, 0.5), (0.0, 0.0)),  # on the post
        ((-4.52, 1.5), (0.0, 0.0)),  # behind our goal line, beside the goal
        ((7.0, 5.0), (3.0, 3.0)),  # far off the field
        ((float("nan"), 0.0), (0.0, float("nan"))),  # lost / broken ball
        ((-4.45, 0.9), (0.0, 0.0)),  # hugging the goal line in our area
        ((-4.0, 0.0), (50.0, -80.0)),  # absurd velocity
    ],
)
def test_odd_balls_give_finite_targets_on_the_field(ball, vel):
    w = world(ball=ball, ball_vel=vel, ours=[(0, -4.0, 0.3)], theirs=[(1, -3.0, 0.0)])
    g = Goalie()
    for phase in (Phase.RUNNING, Phase.STOP, Phase.PENALTY_PREPARE):
        it = g.step(ctx(w, game(phase, ours=False)), w.our_robot(0))
        x, y = it.pos
        assert math.isfinite(x) and math.isfinite(y)
        assert -HL <= x <= HL and abs(y) <= FIELD_B.half_width
        assert it.heading is None or math.isfinite(it.heading)
        assert math.isfinite(g.estimated_time(ctx(w), w.our_robot(0)))


def test_halt_holds_position_and_estimated_time_is_travel_time():
    w = world(ball=(0, 0), ours=[(0, -2.0, 1.0)])
    g = Goalie()
    it = g.step(ctx(w, game(Phase.HALT)), w.our_robot(0))
    assert it.pos == (-2.0, 1.0)
    far = g.estimated_time(ctx(w), w.our_robot(0))
    w2 = world(ball=(0, 0), ours=[(0, -4.1, 0.0)])
    assert g.estimated_time(ctx(w2), w2.our_robot(0)) < far
    assert g.status is Status.IN_PROGRESS
