"""The skill framework, legal targets, the ball view and prediction, and kick arithmetic."""

import math

import numpy as np
import pytest
from skill_world import FIELD, ctx, game, robot, world

from smallsize.perception.trajectory import BallTrajectory
from smallsize.skills.approach import Approach, ApproachState
from smallsize.skills.ball import BallPredictor, ball_view
from smallsize.skills.base import IllegalTransition, make_intent
from smallsize.skills.kicking import (
    flat_arrival,
    flat_kick_for_arrival,
    goal_target,
    kick_speed_for,
    lane_clearance,
)
from smallsize.skills.legal import legal_point, point_is_legal
from smallsize.world.game_state import Phase

# ----- skill base and intents ------------------------------------------------------------


def test_a_transition_outside_the_table_is_refused():
    a = Approach()
    a.go(ApproachState.GO_BEHIND, "already there: a no-op", 0.0)
    a.go(ApproachState.BLOCKED, "ball unknown", 0.0)
    with pytest.raises(IllegalTransition):
        a.go(ApproachState.CONTROL, "BLOCKED may only go back to GO_BEHIND", 0.0)


def test_every_change_of_state_records_why():
    a = Approach()
    a.go(ApproachState.BLOCKED, "ball unknown", 1.0)
    assert a.describe()["state"] == "blocked"
    assert a.history[-1] == (1.0, "blocked", "ball unknown")


def test_make_intent_never_passes_nan_or_illegal_kicks_on():
    it = make_intent((math.nan, 1.0), math.nan, fallback=(2.0, 3.0), kick_speed=9.0)
    assert it.pos == (2.0, 3.0)
    assert it.heading is None
    assert it.kick_speed == 6.5
    chip = make_intent((0, 0), 0.0, kick_speed=9.0, kick_angle_deg=45.0)
    assert chip.kick_speed == 6.5 and chip.kick_angle_deg == 45.0  # the rule; the kicker its own
    none = make_intent((0, 0), kick_speed=math.nan, dribbler_rpm=math.inf, max_speed=-1)
    assert none.kick_speed == 0.0 and none.dribbler_rpm == 0.0 and none.max_speed is None


# ----- legal targets ---------------------------------------------------------------------


def test_non_goalies_are_kept_out_of_our_defense_area_the_goalie_is_not():
    c = ctx(world(), goalie=5)
    inside = (-4.2, 0.2)
    p = legal_point(c, 1, inside)
    assert not FIELD.in_defense_area(p, True, 0.09)
    assert np.allclose(legal_point(c, 5, inside), inside)


def test_attackers_stay_out_of_their_area_and_further_in_stop():
    near = (3.45, 0.0)  # just in front of their area (x from 3.5)
    running = legal_point(ctx(world()), 1, near)
    assert running[0] <= 3.5 - 0.09 - 0.049
    stopped = legal_point(ctx(world(), game(Phase.STOP)), 1, near)
    assert stopped[0] <= 3.5 - 0.09 - 0.2 - 0.049


def test_targets_off_the_field_or_nan_are_pulled_in():
    c = ctx(world())
    p = legal_point(c, 1, (9.0, -7.0))
    assert FIELD.in_field(p, 0.1)
    assert np.all(np.isfinite(legal_point(c, 1, (math.nan, 0.0))))
    assert not point_is_legal(c, 1, (math.nan, 0.0))


# ----- the ball ---------------------------------------------------------------------------


def test_an_unseen_ball_keeps_its_last_position():
    seen = ball_view(world(ball=(1.0, 2.0)))
    w = world(ball=(math.nan, math.nan))
    assert not ball_view(w).known
    again = ball_view(w, seen)
    assert again.known and np.allclose(again.pos, (1.0, 2.0)) and again.speed == 0.0


def test_prediction_uses_the_perception_trajectory_when_there_is_one():
    traj = BallTrajectory.flat(0.0, np.zeros(2), np.array([2.0, 0.0]), FIELD.ball_model)
    w = world(ball_vel=(2.0, 0.0), trajectory=traj)
    pred = BallPredictor()
    view = ball_view(w)
    pred.observe(w, view)
    assert pred.trajectory(w, view) is traj


def test_own_prediction_knows_a_fresh_kick_slides_and_a_rolling_ball_rolls():
    pred = BallPredictor()
    w0 = world(t=0.0)
    pred.observe(w0, ball_view(w0))
    w1 = world(ball_vel=(4.0, 0.0), t=1 / 60)
    v1 = ball_view(w1)
    pred.observe(w1, v1)
    kicked = pred.trajectory(w1, v1)
    # Sliding: it loses speed faster than a rolling ball would.
    assert float(np.hypot(*kicked.velocity(1 / 60 + 0.1)[:2])) < 4.0 - 0.2
    # Two frames of rolling deceleration: it is rolling.
    for k, v in ((2, 3.994), (3, 3.988)):
        w = world(ball_vel=(v, 0.0), t=k / 60)
        pred.observe(w, ball_view(w))
    rolling = pred.trajectory(w, ball_view(w))
    assert float(np.hypot(*rolling.velocity(3 / 60 + 0.1)[:2])) > 3.988 - 0.05


def test_own_prediction_of_a_chip_flies():
    pred = BallPredictor()
    w = world(ball_vel=(2.0, 0.0), z=0.1, vz=1.0)
    v = ball_view(w)
    pred.observe(w, v)
    traj = pred.trajectory(w, v)
    assert traj.chipped and traj.touchdowns()


# ----- kick arithmetic ----------------------------------------------------------------------


@pytest.mark.parametrize("distance, arrival", [(1.0, 1.5), (3.0, 1.5), (3.0, 2.2), (0.3, 3.0)])
def test_flat_pass_speed_inverts_the_two_phase_model(distance, arrival):
    kick = flat_kick_for_arrival(distance, arrival, FIELD.ball_model)
    t, v = flat_arrival(distance, kick, FIELD.ball_model)
    assert v == pytest.approx(arrival, abs=0.01)


def test_kick_speed_allows_for_the_robots_own_speed():
    still = robot(0, (0, 0), 0.0)
    moving = robot(0, (0, 0), 0.0, vel=(1.0, 0.0))
    assert kick_speed_for(6.0, still) == pytest.approx(6.0)
    assert kick_speed_for(6.0, moving) < 6.0 - 1.0
    assert kick_speed_for(9.0, still) <= 6.2  # never asks beyond the rule's margin


def test_goal_target_aims_past_a_goalie():
    goalie = robot(0, (4.4, 0.0))
    w = world(ball=(1.5, 0.0), theirs=[goalie])
    gt = goal_target(w, (1.5, 0.0), exclude_id=None)
    assert gt.width > 0
    assert abs(gt.point[1]) > 0.1  # not at the goalie in the middle
    assert abs(gt.point[1]) < FIELD.goal_width / 2


def test_lane_clearance_measures_the_nearest_opponent():
    w = world(theirs=[robot(0, (1.0, 0.3))])
    assert lane_clearance(w, (0, 0), (2, 0), theirs_only=True) == pytest.approx(0.3)
    assert lane_clearance(world(), (0, 0), (2, 0)) == math.inf
