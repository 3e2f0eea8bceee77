"""KickBall at our restart: the push that put the ball in play is the one touch; a strike is
not broken off for a small drift."""

from skill_world import TOUCH, behind, ctx, game, robot, world

from smallsize.skills.ball import ball_view
from smallsize.skills.kick_ball import KickBall, KickBallParams, KickBallState, KickRequest
from smallsize.world.game_state import Phase

S = KickBallState
BALL = (1.0, 0.0)
OUR_FREE_KICK = game(Phase.FREE_KICK, ours=True)
RUNNING = game()
REQ = KickRequest(-0.05, 0.05, 5.0)


def kb_step(s, rob, g, ball=BALL, vel=(0.0, 0.0), req=REQ, t=0.0):
    w = world(ball=ball, ball_vel=vel, ours=[rob], t=t)
    return s.step(ctx(w, g), rob, ball_view(w), None, req)


def lined_up(dist=0.15, across=0.0, heading=0.0):
    x, y = behind(BALL, 0.0, dist)
    return robot(0, (x, y + across), heading)


def in_strike():
    s = KickBall()
    kb_step(s, robot(0, (0.0, 0.5)), OUR_FREE_KICK)
    assert s.state == S.LINE_UP
    kb_step(s, lined_up(), OUR_FREE_KICK)
    assert s.state == S.STRIKE
    return s


# ----- the game turns to running while we touch the ball -----------------------------------


def test_running_while_striking_with_the_ball_at_the_face_is_our_kick():
    s = in_strike()
    # The face pushed the ball a few cm (slowly: no kick seen); the referee says running.
    touching = lined_up(dist=TOUCH + 0.01)
    out = kb_step(s, touching, RUNNING, ball=(1.02, 0.0), vel=(0.3, 0.0), t=0.1)
    assert s.state == S.KICKED and s.restart_kick
    assert out.dribbler_rpm == 0 and out.kick_speed == 0
    # Later frames: it stays done (no GET, no dribbling onto the ball for a second touch).
    out = kb_step(s, touching, RUNNING, ball=(1.04, 0.0), vel=(0.2, 0.0), t=0.2)
    assert s.state == S.KICKED and out.dribbler_rpm == 0


def test_running_while_lining_up_with_the_ball_at_the_face_is_our_kick():
    s = KickBall()
    kb_step(s, robot(0, (0.0, 0.5)), OUR_FREE_KICK)
    assert s.state == S.LINE_UP
    # A line-up that bumped the ball: within TOUCH + 0.04 of the robot centre.
    kb_step(s, lined_up(dist=TOUCH + 0.03), RUNNING, t=0.1)
    assert s.state == S.KICKED and s.restart_kick


def test_running_while_lining_up_away_from_the_ball_is_open_play():
    """The ball came into play without our touch (another robot, or the 10 s rule): get it."""
    s = KickBall()
    kb_step(s, robot(0, (0.0, 0.5)), OUR_FREE_KICK)
    assert s.state == S.LINE_UP
    kb_step(s, lined_up(dist=TOUCH + 0.06), RUNNING, t=0.1)
    assert s.state == S.GET and not s.restart_kick


# ----- the strike holds on through a small drift -------------------------------------------


def test_a_strike_is_kept_through_a_drift_within_twice_the_tolerances():
    p = KickBallParams()
    s = in_strike()
    # Off the line by more than the line-up tolerance (2.5 line_tol) but less than twice it.
    kb_step(s, lined_up(across=p.line_tol * 2.5 * 1.6), OUR_FREE_KICK)
    assert s.state == S.STRIKE
    # Turned by more than the line-up heading tolerance (2 heading_tol), less than twice it.
    kb_step(s, lined_up(heading=p.heading_tol * 2.0 * 1.6), OUR_FREE_KICK)
    assert s.state == S.STRIKE
    # Fallen back beyond strike_distance, within twice it.
    kb_step(s, lined_up(dist=p.strike_distance * 1.5), OUR_FREE_KICK)
    assert s.state == S.STRIKE


def test_a_strike_is_broken_off_beyond_twice_the_tolerances():
    p = KickBallParams()
    s = in_strike()
    kb_step(s, lined_up(across=p.line_tol * 2.5 * 2.2), OUR_FREE_KICK)
    assert s.state == S.LINE_UP
    s = in_strike()
    kb_step(s, lined_up(heading=p.heading_tol * 2.0 * 2.2), OUR_FREE_KICK)
    assert s.state == S.LINE_UP


def test_the_wider_tolerance_does_not_start_a_strike():
    """Only a strike under way gets the slack; lining up still needs the tight line."""
    p = KickBallParams()
    s = KickBall()
    kb_step(s, robot(0, (0.0, 0.5)), OUR_FREE_KICK)
    kb_step(s, lined_up(across=p.line_tol * 2.5 * 1.6), OUR_FREE_KICK)
    assert s.state == S.LINE_UP


# ----- a robot that took our restart, now in another role ----------------------------------


def test_a_fresh_kick_ball_keeps_off_a_ball_this_robot_may_not_touch_again():
    from smallsize.skills.restart import note_restart_kick

    w = world(ball=BALL, ours=[robot(0, (0.6, 0.0))], t=1.0)
    c = ctx(w, RUNNING)
    note_restart_kick(c, 0, BALL)  # robot 0 kicked our free kick; nobody has touched it since
    s = KickBall()  # a new tactic (say, shoot after the play advanced) for the same robot
    out = s.step(c, w.ours[0], ball_view(w), None, REQ)
    assert out.kick_speed == 0 and out.dribbler_rpm == 0
    assert "no double touch" in out.label
    # Far enough from the ball already, or backing off: never closer than it is now.
    assert abs(complex(*out.pos) - complex(*BALL)) >= abs(complex(0.6, 0.0) - complex(*BALL)) - 1e-9
