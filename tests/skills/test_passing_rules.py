"""Rules of the passing scenarios that need no simulator: the fixed aiming rule the delta
margin is compared with, when a pass counts as taken by an opponent, and the kick caps."""

from __future__ import annotations

import math

import pytest
from skill_world import ctx, robot, world

from smallsize.skills.base import make_intent
from smallsize.skills.delta_margin import DeltaMarginParams, DeltaMarginShooter
from smallsize.tactics.receive_pass import ReceivePass, ReceiveState


def fixed(tol_deg: float) -> DeltaMarginShooter:
    return DeltaMarginShooter(DeltaMarginParams(rule="fixed", fixed_tol=math.radians(tol_deg)))


def test_the_fixed_rule_kicks_once_within_its_tolerance_of_the_centre_and_not_before():
    s = fixed(2.0)
    headings = [math.radians(a) for a in (10.0, 6.0, 3.0, 1.5)]
    assert [s.decide(a, -0.2, 0.2) for a in headings] == [False, False, False, True]


def test_the_fixed_rule_ignores_a_closing_range_the_delta_rule_shoots_into():
    """A keeper closing the gap from one side, the robot aimed 4 deg off the centre: the delta
    rule shoots as its margin starts to drop; the fixed rule keeps waiting."""
    alpha = math.radians(4.0)
    g1s = [0.30 - 0.02 * k for k in range(8)]
    delta, fix = DeltaMarginShooter(), fixed(2.0)
    assert any(delta.decide(alpha, -0.3, g1) for g1 in g1s)
    assert not any(fix.decide(alpha, -0.3, g1) for g1 in g1s)


def test_an_unknown_rule_is_refused():
    with pytest.raises(ValueError, match="rule"):
        DeltaMarginParams(rule="sometimes")


def receiving(ball, ball_vel, opponent, z=0.0215):
    rcv = ReceivePass()
    rcv.state = ReceiveState.RECEIVING
    w = world(ball=ball, ball_vel=ball_vel, ours=[robot(1, (2.5, 0.0))], theirs=[opponent], z=z)
    c = ctx(w)
    view = rcv.ball.update(w)
    return rcv._lost(c, w.our_robot(1), view)


def test_a_pass_flying_past_an_opponent_is_not_theirs_a_ball_at_its_feet_is():
    opp = robot(0, (0.5, 0.1))
    # A chip just kicked, not yet seen as airborne, passes 0.1 m from the opponent at 2.5 m/s.
    assert receiving((0.5, 0.0), (2.5, 0.0), opp) == ""
    # The same spot with the ball slow: the opponent has it.
    assert receiving((0.5, 0.0), (0.3, 0.0), opp) == "an opponent has the ball"


def test_intents_cap_chips_at_the_rule_and_leave_the_kicker_limit_to_the_robot():
    chip = make_intent((0.0, 0.0), 0.0, kick_speed=5.0, kick_angle_deg=45.0)
    assert chip.kick_speed == 5.0  # a 6 m/s chip kicker may be asked for 5 m/s
    assert make_intent((0.0, 0.0), 0.0, kick_speed=9.0, kick_angle_deg=30.0).kick_speed == 6.5


def test_a_header_aims_with_the_measured_airborne_face_not_the_flat_calibration():
    """The team's one-touch calibration is of flat balls; a header meets an airborne one, so it
    keeps the face measured for that (tactics/header.AIRBORNE_FACE), calibrated or not. A
    one-touch class that asks for the calibrated face (calibrated_header) still gets it."""
    from smallsize.skills.one_touch_aim import SHARED_KEY, OneTouchParams
    from smallsize.tactics.header import AIRBORNE_FACE, Header

    w = world(ball=(1.0, 0.0), ours=[robot(1, (2.5, 0.8), heading=math.pi)])
    fitted = OneTouchParams(beta=0.45, gamma=0.32)
    for shared in (None, {SHARED_KEY: fitted}):
        h = Header()
        h.step(ctx(w, shared=shared), w.our_robot(1))
        assert h.redirect.params.header_model == AIRBORNE_FACE

    class CalibratedHeader(Header):
        calibrated_header = True

    c = CalibratedHeader()
    c.step(ctx(w, shared={SHARED_KEY: fitted}), w.our_robot(1))
    assert c.redirect.params.header_model == fitted
