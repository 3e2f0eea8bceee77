"""Ball-handling tactics on hand-built worlds: odd inputs never give NaN or illegal intents, the
registry builds every tactic from play-file lines, and the tactic state machines follow their
transitions and report the statuses of the registry's contract."""

from __future__ import annotations

import math

import numpy as np
import pytest
from ball_helpers import FIELD, TOUCH, ctx, game, robot, world

from smallsize.strategy.playbook_lang import parse_play
from smallsize.tactics.active_def import ActiveDef, ActiveDefState
from smallsize.tactics.base import Status
from smallsize.tactics.one_touch import OneTouch, OneTouchState
from smallsize.tactics.pass_ball import PassBall, PassState
from smallsize.tactics.place_ball import PlaceBall
from smallsize.tactics.position_for_kick import PositionForKick, PositionState
from smallsize.tactics.receive_pass import ReceivePass, ReceiveState
from smallsize.tactics.registry import build
from smallsize.tactics.shoot import Shoot
from smallsize.tactics.signals import PassPlan
from smallsize.tactics.steal import Steal, StealState
from smallsize.world.game_state import Phase

PLAY = """PLAY all ball tactics
APPLICABLE offense
ROLE 1
  shoot
  shoot noaim chip speed=4
  shoot deflect
  pass 2 speed=3
  chip_pass 2
  clear
  steal
  active_def
  position_for_kick {F 0.9 0.3}
  place_ball
ROLE 2
  receive_pass {F rect 0.2 -0.8 0.8 0.8}
  receive_chip
  one_touch
  receive_deflection {F circle 0.6 0.3 0.3}
  header
"""


def all_tactics():
    play = parse_play(PLAY)
    return [build(c) for role in play.roles for c in role.tactics]


def test_the_registry_builds_every_ball_tactic_from_play_lines():
    names = [t.name for t in all_tactics()]
    assert {
        "shoot",
        "pass",
        "chip_pass",
        "clear",
        "steal",
        "active_def",
        "position_for_kick",
        "place_ball",
        "receive_pass",
        "receive_chip",
        "one_touch",
        "receive_deflection",
        "header",
    } <= set(names)
    shoot = all_tactics()[1]
    assert shoot.mode == "noaim" and shoot.chip and shoot.speed == 4.0
    assert all(t.is_active for t in all_tactics())


ODD = {
    "ball unseen": dict(ball=(math.nan, math.nan)),
    "ball in our defense area": dict(ball=(-4.1, 0.3)),
    "ball in their defense area": dict(ball=(4.1, -0.2)),
    "ball off the field": dict(ball=(2.0, 3.25)),
    "ball flying at us": dict(ball=(0.0, 0.0), ball_vel=(6.0, 0.5)),
    "ball on an opponent's dribbler": dict(ball=(0.6, 0.0), theirs=[robot(0, (0.7, 0.0), math.pi)]),
}
PHASES = [
    game(),
    game(Phase.STOP),
    game(Phase.FREE_KICK, ours=True),
    game(Phase.FREE_KICK, ours=False),
    game(Phase.HALT),
    game(Phase.BALL_PLACEMENT, ours=True, placement=(1.0, 1.0)),
]


def legal_intent(it, goalie: bool) -> None:
    assert all(math.isfinite(v) for v in it.pos)
    assert it.heading is None or math.isfinite(it.heading)
    assert 0.0 <= it.kick_speed <= 6.5
    assert 0.0 <= it.kick_angle_deg <= 80.0
    if not goalie and not it.allow_own_defense_area:
        assert not FIELD.in_defense_area(it.pos, True, 0.09)
    if not it.allow_their_defense_area:
        assert not FIELD.in_defense_area(it.pos, False, 0.09)


@pytest.mark.parametrize("case", list(ODD))
def test_odd_inputs_give_valid_legal_intents_and_no_kick_at_an_unplayable_ball(case):
    kw = dict(ODD[case])
    theirs = kw.pop("theirs", [])
    for g in PHASES:
        for tactic in all_tactics():
            shared: dict = {}
            for k in range(3):
                me = robot(1, (-1.0 + 0.01 * k, 0.5), 0.0)
                mate = robot(2, (1.5, -1.0), math.pi)
                w = world(ours=[me, mate], theirs=theirs, t=k / 60, **kw)
                c = ctx(w, g, shared=shared, roles={1: 1, 2: 2})
                it = tactic.step(c, me)
                legal_intent(it, goalie=False)
                assert isinstance(tactic.status, Status)
                unplayable = case in (
                    "ball unseen",
                    "ball in our defense area",
                    "ball in their defense area",
                    "ball off the field",
                )
                stopped = g.phase in (Phase.STOP, Phase.HALT, Phase.BALL_PLACEMENT) or (
                    g.phase is Phase.FREE_KICK and not g.ours
                )
                if unplayable or stopped:
                    assert it.kick_speed == 0.0, (tactic.name, case, g.phase)
                keep_off = g.phase is Phase.STOP or (g.phase is Phase.FREE_KICK and not g.ours)
                if keep_off and case != "ball unseen" and k == 2:
                    # The rules keep robots 0.5 m (edge) off the ball: the target does too
                    # (where the field and the defense areas leave room for it).
                    d = math.hypot(it.pos[0] - w.ball.pos[0], it.pos[1] - w.ball.pos[1])
                    assert d >= 0.59 or not FIELD.in_field(w.ball.pos[:2], -0.7), (
                        tactic.name,
                        case,
                        g.phase,
                        d,
                    )
            # estimated_time feeds role assignment: always a finite number.
            assert math.isfinite(tactic.estimated_time(c, me))
            assert np.all(np.isfinite(tactic.target(c)))


# ----- position_for_kick -----------------------------------------------------------------


def pfk_step(t, rob, g, ball=(1.0, 0.0)):
    w = world(ball=ball, ours=[rob])
    return t.step(ctx(w, g), rob)


def test_position_for_kick_waits_in_place_until_the_restart_is_ready():
    t = PositionForKick()
    prep = game(Phase.KICKOFF_PREPARE, ours=True)
    out = pfk_step(t, robot(1, (-1.0, 1.0)), prep)
    assert t.state == PositionState.MOVING and t.status == Status.IN_PROGRESS
    assert out.max_speed is None  # only STOP limits the speed, not the preparation
    spot = np.array(out.pos)
    assert math.hypot(*(spot - (1.0, 0.0))) == pytest.approx(0.2)
    pfk_step(t, robot(1, spot, out.heading), prep)
    assert t.state == PositionState.IN_PLACE and t.status == Status.IN_PROGRESS
    pfk_step(t, robot(1, spot + 0.2, out.heading), prep)
    assert t.state == PositionState.MOVING
    pfk_step(t, robot(1, spot, out.heading), prep)
    pfk_step(t, robot(1, spot, out.heading), game(Phase.KICKOFF, ours=True))
    assert t.state == PositionState.READY and t.status == Status.SUCCEEDED


def test_position_for_kick_keeps_off_the_ball_in_stop_and_succeeds_when_in_play():
    t = PositionForKick()
    out = pfk_step(t, robot(1, (-1.0, 1.0)), game(Phase.STOP))
    assert math.hypot(out.pos[0] - 1.0, out.pos[1]) >= 0.5 + 0.09
    pfk_step(t, robot(1, (-1.0, 1.0)), game())
    assert t.status == Status.SUCCEEDED


# ----- pass ---------------------------------------------------------------------------------


def test_pass_fails_without_a_receiver_and_announces_with_one():
    p = PassBall(receiver_role=2)
    me = robot(1, (-0.3, 0.0))
    for k in range(80):
        w = world(ball=(0.0, 0.0), ours=[me], t=k / 60)
        p.step(ctx(w), me)
    assert p.state == PassState.FAILED and p.status == Status.FAILED
    p = PassBall(receiver_role=2)
    shared: dict = {}
    me = robot(1, (-1.0, 0.5))
    mate = robot(2, (3.0, 0.0), math.pi)
    w = world(ball=(0.0, 0.0), ours=[me, mate])
    p.step(ctx(w, shared=shared, roles={2: 2}), me)
    plan = shared["passes"].by_passer(1)
    assert plan.receiver_id == 2 and plan.kind == "flat"
    assert math.hypot(plan.target[0] - (3.0 - TOUCH), plan.target[1]) < 1e-6
    assert plan.eta > 0.0 and p.status == Status.IN_PROGRESS


def test_pass_kicks_only_once_the_receiver_is_ready_or_it_waited_too_long():
    p = PassBall(receiver_id=2)
    shared: dict = {}
    me = robot(1, (-TOUCH, 0.0), 0.0)
    mate = robot(2, (3.0, 0.0), math.pi)
    kicks = []
    for k in range(int(1.4 * 60)):
        w = world(ball=(0.0, 0.0), ours=[me, mate], t=k / 60)
        kicks.append(p.step(ctx(w, shared=shared), me).kick_speed)
    assert max(kicks) == 0.0 and p.status == Status.BUSY  # at the ball, waiting
    shared["passes"].set_ready(2, True)
    outs = [
        p.step(ctx(world(ball=(0.0, 0.0), ours=[me, mate], t=t), shared=shared), me)
        for t in (1.5, 1.52, 1.54)
    ]
    assert max(o.kick_speed for o in outs) > 0.0


# ----- receive_pass ---------------------------------------------------------------------------


def test_receiver_positions_reports_ready_receives_and_loses_the_pass():
    r = ReceivePass()
    shared: dict = {}
    mate = robot(1, (0.0, 0.0))
    me = robot(2, (2.0, 0.5), math.pi)
    w = world(ball=(0.1, 0.0), ours=[mate, me])
    r.step(ctx(w, shared=shared), me)
    assert r.state == ReceiveState.POSITION
    assert 2 in shared["receiver_offers"]
    spot = r.spot
    centre, heading = r.wait_pose((0.1, 0.0), spot)
    there = robot(2, centre, heading)
    shared["passes"].announce(PassPlan(1, 2, tuple(spot), "flat", 2.8, 2.0, 0.0))
    r.step(ctx(world(ball=(0.1, 0.0), ours=[mate, there], t=0.1), shared=shared), there)
    assert r.state == ReceiveState.READY and shared["passes"].for_receiver(2).receiver_ready
    shared["passes"].kicked(1, 0.2)
    r.step(
        ctx(world(ball=(0.3, 0.0), ball_vel=(2.7, 0.0), ours=[mate, there], t=0.25), shared=shared),
        there,
    )
    assert r.state == ReceiveState.RECEIVING and r.status == Status.BUSY
    opp = robot(0, (1.0, 0.1), math.pi)  # the ball sits at an opponent's face
    r.step(
        ctx(world(ball=(0.9, 0.1), ours=[mate, there], theirs=[opp], t=0.5), shared=shared), there
    )
    assert r.state == ReceiveState.LOST and r.status == Status.FAILED


def test_receiver_controls_the_ball_on_its_face():
    r = ReceivePass()
    shared: dict = {}
    me = robot(2, (2.0, 0.0), math.pi)
    ball = (2.0 - TOUCH, 0.0)
    r.state = ReceiveState.RECEIVING
    for k in range(5):
        w = world(ball=ball, ball_vel=(0.05, 0.0), ours=[me], t=k / 60)
        r.step(ctx(w, shared=shared), me)
    assert r.state == ReceiveState.CONTROLLED and r.status == Status.SUCCEEDED


# ----- one_touch --------------------------------------------------------------------------------


def test_one_touch_redirects_a_fitting_pass_and_turns_for_a_bad_angle():
    good = OneTouch()
    me = robot(2, (3.0, 1.0), -math.pi / 2)
    w = world(ball=(3.3, -1.5), ball_vel=(-0.3, 2.5), ours=[me])
    good.step(ctx(w), me)
    assert good.state == OneTouchState.REDIRECTING and good.status == Status.BUSY
    bad = OneTouch()
    me = robot(2, (2.0, 0.0), math.pi)
    w = world(ball=(-1.0, 0.0), ball_vel=(3.0, 0.0), ours=[me])  # straight through: 180 deg
    bad.step(ctx(w), me)
    assert bad.state == OneTouchState.TURN_SHOOT


def test_one_touch_waits_and_offers_its_face_before_the_pass():
    t = OneTouch()
    shared: dict = {}
    me = robot(2, (3.0, 1.0), -math.pi / 2)
    t.step(ctx(world(ball=(3.3, -1.5), ours=[me]), shared=shared), me)
    assert t.state == OneTouchState.WAITING and t.status == Status.IN_PROGRESS
    offer = shared["receiver_offers"][2]
    assert offer.kind == "one_touch" and offer.shot_target is not None


# ----- steal and active_def --------------------------------------------------------------


def test_steal_presses_a_holder_and_takes_a_loose_ball():
    s = Steal()
    me = robot(1, (1.2, 0.0), math.pi)
    opp = robot(0, (0.5, 0.0), 0.0)  # ball at its face
    out = s.step(ctx(world(ball=(0.6, 0.0), ours=[me], theirs=[opp])), me)
    assert s.state == StealState.PRESS and out.dribbler_rpm > 0
    s.step(ctx(world(ball=(0.9, 0.0), ours=[me], theirs=[robot(0, (-0.5, 0.0))])), me)
    assert s.state == StealState.TAKE
    held = robot(1, (0.9 + TOUCH, 0.0), math.pi)
    s.step(ctx(world(ball=(0.9, 0.0), ours=[held], theirs=[robot(0, (-0.5, 0.0))])), held)
    s.step(ctx(world(ball=(0.9, 0.0), ours=[held], theirs=[robot(0, (-0.5, 0.0))])), held)
    assert s.state == StealState.HAVE and s.status == Status.SUCCEEDED


def test_active_def_switches_to_steal_after_the_opponent_holds_on():
    a = ActiveDef()
    me = robot(1, (-1.5, 0.0), 0.0)
    opp = robot(0, (-0.5, 0.0), math.pi)
    for k in range(30):
        a.step(ctx(world(ball=(-0.6, 0.0), ours=[me], theirs=[opp], t=k / 60)), me)
    assert a.state == ActiveDefState.STEAL


# ----- shoot and place_ball statuses --------------------------------------------------------


def test_shoot_is_busy_at_the_ball_and_in_progress_far_from_it():
    s = Shoot()
    far = robot(1, (-2.0, 1.0))
    s.step(ctx(world(ball=(1.0, 0.0), ours=[far])), far)
    assert s.status == Status.IN_PROGRESS
    near = robot(1, (1.0 - TOUCH, 0.0), 0.0)
    s.step(ctx(world(ball=(1.0, 0.0), ours=[near])), near)
    assert s.status == Status.BUSY


def test_place_ball_without_a_target_waits():
    p = PlaceBall()
    me = robot(1, (0.0, 0.0))
    out = p.step(ctx(world(ball=(1.0, 0.0), ours=[me]), game(Phase.BALL_PLACEMENT, ours=True)), me)
    assert p.status == Status.IN_PROGRESS and out.pos == (0.0, 0.0)


def test_one_touch_uses_the_teams_calibrated_coefficients():
    from smallsize.skills.one_touch_aim import SHARED_KEY, OneTouchParams

    cal = OneTouchParams(beta=0.2, gamma=0.6)
    t = OneTouch()
    me = robot(2, (3.0, 1.0), -math.pi / 2)
    t.step(ctx(world(ball=(3.3, -1.5), ours=[me]), shared={SHARED_KEY: cal}), me)
    assert t.redirect.params.model == cal
