"""Per-transition tests of the ball-handling skill state machines, on hand-built worlds."""

import math

import numpy as np
import pytest
from skill_world import FIELD, TOUCH, behind, ctx, game, on_face_pose, robot, world

from smallsize.perception.trajectory import BallTrajectory
from smallsize.skills.aim_kick import AimKick, AimKickState
from smallsize.skills.approach import Approach, ApproachState
from smallsize.skills.ball import ball_view
from smallsize.skills.dribble import Dribble, DribbleParams, DribbleState
from smallsize.skills.intercept import Intercept, InterceptParams, InterceptState, plan_intercept
from smallsize.skills.kick_ball import KickBall, KickBallState, KickRequest
from smallsize.skills.redirect import Redirect, RedirectParams, RedirectState, plan_contact
from smallsize.world.game_state import Phase

A = ApproachState


def step_approach(skill, ball, rob, aim=0.0, g=None, goalie=None):
    w = world(ball=ball, ours=[rob])
    return skill.step(ctx(w, g, goalie=goalie), rob, ball_view(w), aim)


# ----- approach ------------------------------------------------------------------------------


def test_approach_goes_behind_then_touches_then_controls():
    s = Approach()
    out = step_approach(s, (1.0, 0.0), robot(0, (2.0, 0.5), math.pi))
    assert s.state == A.GO_BEHIND and out.avoid_ball  # from in front: around the ball
    step_approach(s, (1.0, 0.0), robot(0, behind((1.0, 0.0), 0.0, 0.25), 0.0))
    assert s.state == A.TOUCH
    out = step_approach(s, (1.0, 0.0), robot(0, on_face_pose((1.0, 0.0), 0.0), 0.0))
    assert s.state == A.CONTROL and out.dribbler_rpm > 0


def test_approach_touch_falls_back_when_the_robot_leaves_the_cone():
    s = Approach()
    step_approach(s, (1.0, 0.0), robot(0, behind((1.0, 0.0), 0.0, 0.25), 0.0))
    assert s.state == A.TOUCH
    step_approach(s, (1.0, 0.0), robot(0, (1.0, 0.3), 0.0))  # beside the ball
    assert s.state == A.GO_BEHIND


def test_approach_control_to_touch_when_the_ball_slips_and_to_go_behind_when_lost():
    s = Approach()
    step_approach(s, (1.0, 0.0), robot(0, on_face_pose((1.0, 0.0), 0.0), 0.0))
    assert s.state == A.CONTROL
    step_approach(s, (1.0, 0.0), robot(0, behind((1.0, 0.0), 0.0, 0.2), 0.0))
    assert s.state == A.TOUCH
    s.go(A.CONTROL, "test", 0.0)
    step_approach(s, (1.0, 0.0), robot(0, (1.0, 1.0), 0.0))
    assert s.state == A.GO_BEHIND


def test_approach_is_blocked_by_an_unknown_ball_and_recovers():
    s = Approach()
    out = step_approach(s, (math.nan, math.nan), robot(0, (0.0, 0.0)))
    assert s.state == A.BLOCKED and out.pos == (0.0, 0.0)
    step_approach(s, (1.0, 0.0), robot(0, (0.0, 0.0)))
    assert s.state == A.GO_BEHIND


def test_approach_to_a_ball_in_our_defense_area_waits_outside_unless_goalie():
    ball = (-4.2, 0.0)  # deep in our area
    s = Approach()
    out = step_approach(s, ball, robot(1, (-2.0, 0.0)), aim=0.0)
    assert s.state == A.BLOCKED
    assert not FIELD.in_defense_area(out.pos, True, 0.09)
    g = Approach()
    out = step_approach(g, ball, robot(5, (-4.0, 0.5)), aim=0.0, goalie=5)
    assert g.state != A.BLOCKED and out.allow_own_defense_area


# ----- intercept -----------------------------------------------------------------------------


def rolling(pos, vel):
    return BallTrajectory.flat(0.0, np.array(pos, float), np.array(vel, float), FIELD.ball_model)


def test_a_robot_near_the_path_steps_onto_it():
    traj = rolling((0.0, 0.0), (2.0, 0.0))
    r = robot(0, (2.5, 0.3), math.pi)
    plan = plan_intercept(traj, r, 0.0, InterceptParams())
    assert plan is not None
    assert plan.ball_point[0] == pytest.approx(2.5 - TOUCH, abs=0.12)  # beside the robot
    assert abs(math.remainder(plan.heading - math.pi, 2 * math.pi)) < 1e-6  # facing the ball


def test_a_far_robot_meets_the_ball_where_it_gets_first():
    traj = rolling((0.0, 0.0), (1.5, 0.0))
    r = robot(0, (1.5, 1.5), 0.0)
    plan = plan_intercept(traj, r, 0.0, InterceptParams())
    assert plan is not None
    assert plan.t_robot + InterceptParams().slack <= plan.t_ball + 1e-9


def test_no_intercept_for_a_ball_running_away_from_a_slow_chase():
    traj = rolling((0.0, 0.0), (5.0, 0.0))
    assert plan_intercept(traj, robot(0, (-3.0, 0.0)), 0.0, InterceptParams()) is None


def intercept_step(s, ball, vel, rob, t=0.0):
    w = world(ball=ball, ball_vel=vel, ours=[rob], t=t)
    traj = BallTrajectory.flat(t, np.array(ball, float), np.array(vel, float), FIELD.ball_model)
    return s.step(ctx(w), rob, ball_view(w), traj)


def test_intercept_move_wait_and_back_to_move():
    s = Intercept()
    intercept_step(s, (0.0, 0.0), (2.0, 0.0), robot(0, (3.0, 0.4), math.pi))
    assert s.state == InterceptState.MOVE
    target = s.plan.robot_point
    intercept_step(s, (0.0, 0.0), (2.0, 0.0), robot(0, target, s.plan.heading))
    assert s.state == InterceptState.WAIT
    intercept_step(s, (0.0, 0.0), (2.0, 0.0), robot(0, target + np.array([0.0, 0.3]), math.pi))
    assert s.state == InterceptState.MOVE


def test_intercept_control_secure_and_missed():
    s = Intercept()
    ball = (1.0, 0.0)
    intercept_step(s, ball, (0.1, 0.0), robot(0, on_face_pose(ball, 0.0), 0.0))
    assert s.state == InterceptState.CONTROL
    s = Intercept()
    out = intercept_step(s, ball, (0.3, 0.0), robot(0, (0.6, 0.2), 0.0))
    assert s.state == InterceptState.SECURE and out.dribbler_rpm >= 0
    s = Intercept()
    intercept_step(s, (3.0, 0.0), (4.0, 0.0), robot(0, (1.0, 0.0), 0.0))
    assert s.state == InterceptState.MISSED
    intercept_step(s, (3.0, 0.0), (-2.0, 0.0), robot(0, (1.0, 0.0), 0.0))
    assert s.state == InterceptState.MOVE  # coming back our way: reachable again


# ----- aim and kick --------------------------------------------------------------------------


def aim_step(s, heading, lo=-0.1, hi=0.1, ball_on_face=True, vel=(0.0, 0.0), t=0.0, **kw):
    ball = (1.0, 0.0)
    pos = on_face_pose(ball, heading) if ball_on_face else (0.0, 1.0)
    r = robot(0, pos, heading)
    w = world(ball=ball, ball_vel=vel, ours=[r], t=t)
    return s.step(ctx(w), r, ball_view(w), lo, hi, kick_speed=5.0, **kw)


def test_aim_waits_while_the_margin_improves_then_kicks():
    s = AimKick()
    for h in (0.09, 0.06, 0.04):
        out = aim_step(s, h)
        assert s.state == AimKickState.TURN and out.kick_speed == 0.0
    out = aim_step(s, 0.04)  # stopped improving
    assert s.state == AimKickState.KICK and out.kick_speed == 5.0 and out.dribbler_rpm == 0


def test_aim_does_not_kick_when_told_to_wait():
    s = AimKick()
    for h in (0.0, 0.0, 0.0):
        aim_step(s, h, may_kick=False)
    assert s.state == AimKickState.TURN


def test_aim_lost_and_found_and_kicked():
    s = AimKick()
    aim_step(s, 0.0, ball_on_face=False)
    assert s.state == AimKickState.LOST
    aim_step(s, 0.0)
    assert s.state == AimKickState.TURN
    aim_step(s, 0.0, mode="now")
    assert s.state == AimKickState.KICK
    # The ball leaves along the heading.
    r = robot(0, (0.7, 0.0), 0.0)
    w = world(ball=(0.95, 0.0), ball_vel=(5.0, 0.0), ours=[r])
    s.step(ctx(w), r, ball_view(w), -0.1, 0.1, kick_speed=5.0)
    assert s.state == AimKickState.KICKED


def test_aim_kick_that_never_fires_is_lost():
    s = AimKick()
    aim_step(s, 0.0, mode="now", t=0.0)
    assert s.state == AimKickState.KICK
    aim_step(s, 0.0, ball_on_face=False, t=1.0)
    assert s.state == AimKickState.LOST


def test_turning_with_the_ball_is_rate_limited():
    s = AimKick()
    out = aim_step(s, 0.0, lo=1.4, hi=1.6)
    assert 0.0 < out.heading <= s.params.turn_step + 1e-9


# ----- kick_ball (get + aim, restart strike) ------------------------------------------------


def kb_step(s, ball, rob, g=None, vel=(0.0, 0.0), req=None, reachable=True):
    w = world(ball=ball, ball_vel=vel, ours=[rob])
    req = req or KickRequest(-0.05, 0.05, 5.0)
    return s.step(ctx(w, g), rob, ball_view(w), None, req, reachable=reachable)


def test_open_play_gets_the_ball_then_aims():
    s = KickBall()
    req = KickRequest(0.3, 0.4, 5.0)  # not aimed yet: no kick
    kb_step(s, (1.0, 0.0), robot(0, (0.0, 0.0)), req=req)
    assert s.state == KickBallState.GET
    kb_step(s, (1.0, 0.0), robot(0, on_face_pose((1.0, 0.0), 0.0), 0.0), req=req)
    assert s.state == KickBallState.AIM
    kb_step(s, (1.0, 0.0), robot(0, (0.0, 1.0), 0.0), req=req)  # ball gone from the face
    kb_step(s, (1.0, 0.0), robot(0, (0.0, 1.0), 0.0), req=req)
    assert s.state == KickBallState.GET


def test_our_restart_lines_up_and_strikes_without_dribbling():
    g = game(Phase.FREE_KICK, ours=True)
    s = KickBall()
    out = kb_step(s, (1.0, 0.0), robot(0, (0.0, 0.5)), g)
    assert s.state == KickBallState.LINE_UP and out.dribbler_rpm == 0
    lined = robot(0, behind((1.0, 0.0), 0.0, 0.15), 0.0)
    out = kb_step(s, (1.0, 0.0), lined, g)
    assert s.state == KickBallState.STRIKE and out.kick_speed == 5.0 and out.dribbler_rpm == 0
    kb_step(s, (1.0, 0.0), robot(0, (1.0, 0.5), 0.0), g)
    assert s.state == KickBallState.LINE_UP
    kb_step(s, (1.0, 0.0), lined, g)
    # The ball leaves; meanwhile the game has turned to running: still the restart's kick.
    kb_step(s, (1.0, 0.0), robot(0, behind((1.0, 0.0), 0.0, 0.15), 0.0), game(), vel=(5, 0))
    assert s.state == KickBallState.KICKED and s.restart_kick


def test_an_unreachable_ball_is_held_off_and_resumed():
    s = KickBall()
    out = kb_step(s, (1.0, 0.0), robot(0, (0.0, 0.0)), reachable=False)
    assert s.state == KickBallState.HOLD and out.avoid_ball and out.kick_speed == 0
    kb_step(s, (1.0, 0.0), robot(0, (0.0, 0.0)))
    assert s.state == KickBallState.GET


# ----- redirect (one-touch, header) -----------------------------------------------------------


def test_contact_plan_puts_the_face_centre_on_the_ball_path():
    traj = rolling((0.0, 2.0), (0.0, -3.0))  # coming down the y axis
    r = robot(0, (0.1, 0.0), -math.pi / 2)
    plan = plan_contact(traj, r, 0.0, lambda p: np.array([4.5, 0.0]), RedirectParams())
    assert plan is not None
    assert plan.ball_point[0] == pytest.approx(0.0, abs=1e-9)  # on the path
    face = plan.robot_point + TOUCH * np.array([math.cos(plan.heading), math.sin(plan.heading)])
    assert np.allclose(face, plan.ball_point)
    # The predicted ball goes at the target.
    d = np.array([4.5, 0.0]) - plan.ball_point
    assert (
        abs(math.atan2(plan.predicted_v1[1], plan.predicted_v1[0]) - math.atan2(d[1], d[0])) < 2e-3
    )


def test_header_contact_is_where_the_chip_comes_down_through_half_height():
    traj = BallTrajectory.chip(
        0.0,
        np.array([0.0, 0.0, 0.0215]),
        np.array([1.8, 0.0, 1.8]),
        FIELD.ball_model,
        FIELD.chip_model,
    )
    r = robot(0, (0.75, 0.0), math.pi)
    plan = plan_contact(
        traj, r, 0.0, lambda p: np.array([0.75, 2.0]), RedirectParams(), header=True
    )
    assert plan is not None and plan.kick_speed == 0.0
    assert float(traj.position(plan.t_ball)[2]) == pytest.approx(0.075, abs=0.01)
    assert float(traj.velocity(plan.t_ball)[2]) < 0


def redirect_step(s, ball, vel, rob, t=0.0):
    w = world(ball=ball, ball_vel=vel, ours=[rob], t=t)
    traj = BallTrajectory.flat(t, np.array(ball, float), np.array(vel, float), FIELD.ball_model)
    return s.step(
        ctx(w),
        rob,
        ball_view(w),
        traj,
        lambda p: np.array([4.5, 0.0]),
        wait_point=rob.pos,
        wait_heading=rob.heading,
    )


def test_redirect_waits_positions_strikes_and_is_done():
    s = Redirect()
    r = robot(0, (2.5, 0.9), -math.pi / 2)
    redirect_step(s, (2.5, 0.0), (0.0, 0.0), r)
    assert s.state == RedirectState.WAIT
    out = redirect_step(s, (2.5, -2.0), (0.0, 3.0), r)
    assert s.state == RedirectState.POSITION and out.kick_speed == 0.0
    at = robot(0, s.plan.robot_point, s.plan.heading)
    out = redirect_step(s, (2.5, 0.5), (0.0, 2.5), at, t=0.5)
    assert s.state == RedirectState.STRIKE and out.kick_speed > 0
    redirect_step(s, tuple(s.plan.ball_point), (0.0, 0.5), at, t=0.6)  # touching
    redirect_step(s, tuple(s.plan.ball_point + [0.2, -0.1]), (4.0, -1.0), at, t=0.65)
    assert s.state == RedirectState.DONE


def test_redirect_strike_back_to_position_and_missed_then_again():
    s = Redirect()
    r = robot(0, (2.5, 0.9), -math.pi / 2)
    redirect_step(s, (2.5, -2.0), (0.0, 3.0), r)
    s.go(RedirectState.STRIKE, "test", 0.0)
    redirect_step(s, (2.5, -2.0), (0.0, 3.0), r, t=0.0)  # still far away
    assert s.state == RedirectState.POSITION
    redirect_step(s, (2.5, 2.0), (0.0, 3.0), r, t=1.0)  # went by untouched
    assert s.state == RedirectState.MISSED
    redirect_step(s, (2.5, -2.0), (0.0, 3.0), r, t=2.0)  # a new pass
    assert s.state == RedirectState.POSITION


# ----- dribble -------------------------------------------------------------------------------


def dribble_step(s, ball, rob, dest, vel=(0.0, 0.0), t=0.0):
    w = world(ball=ball, ball_vel=vel, ours=[rob], t=t)
    return s.step(ctx(w), rob, ball_view(w), dest)


def test_dribble_grab_carry_arrive_and_leave():
    dest = (2.0, 0.0)
    s = Dribble()
    dribble_step(s, (1.0, 0.0), robot(0, (0.0, 0.5)), dest)
    assert s.state == DribbleState.GRAB and s.mode == "push"
    held = robot(0, on_face_pose((1.0, 0.0), 0.0), 0.0)
    dribble_step(s, (1.0, 0.0), held, dest)  # approach sees the ball on the face
    dribble_step(s, (1.0, 0.0), held, dest)
    assert s.state == DribbleState.CARRY
    out = dribble_step(s, (1.0, 0.0), held, dest)
    assert out.dribbler_rpm > 0 and out.max_speed <= s.params.push_speed
    there = robot(0, on_face_pose(dest, 0.0), 0.0)
    dribble_step(s, dest, there, dest)
    assert s.state == DribbleState.ARRIVED
    dribble_step(s, (2.3, 0.0), robot(0, on_face_pose((2.3, 0.0), 0.0), 0.0), dest)
    assert s.state == DribbleState.CARRY
    dribble_step(s, (2.3, 0.0), robot(0, (0.0, 1.0), 0.0), dest)
    assert s.state == DribbleState.GRAB


def test_dribble_releases_at_the_distance_limit_and_regrabs():
    s = Dribble(DribbleParams(max_distance=0.5))
    held = robot(0, on_face_pose((1.0, 0.0), 0.0), 0.0)
    for _ in range(2):
        dribble_step(s, (1.0, 0.0), held, (3.0, 0.0))
    assert s.state == DribbleState.CARRY
    dribble_step(s, (1.6, 0.0), robot(0, on_face_pose((1.6, 0.0), 0.0), 0.0), (3.0, 0.0))
    assert s.state == DribbleState.RELEASE
    out = dribble_step(s, (1.7, 0.0), robot(0, (1.4, 0.0), 0.0), (3.0, 0.0), t=0.1)
    assert s.state == DribbleState.RELEASE and out.dribbler_rpm == 0
    dribble_step(s, (1.7, 0.0), robot(0, (1.4, 0.0), 0.0), (3.0, 0.0), t=0.5)
    assert s.state == DribbleState.GRAB


def test_dribble_pulls_a_ball_it_cannot_get_behind():
    s = Dribble()
    ball = (1.0, 3.05)  # beyond the touch line; pushing it in needs a robot behind it
    dribble_step(s, ball, robot(0, (1.0, 2.5), math.pi / 2), (1.0, 1.0))
    assert s.mode == "pull"


def test_the_kicker_is_pulsed_so_a_late_radio_command_cannot_kick_twice():
    s = AimKick()
    aim_step(s, 0.0, mode="now")
    assert s.state == AimKickState.KICK
    armed = [aim_step(s, 0.0, t=k / 60).kick_speed > 0 for k in range(1, 7)]
    assert sum(armed) == 2 and not (armed[0] and armed[1])
