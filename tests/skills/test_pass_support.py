"""Chip planning, the double-touch guard and the passer/receiver signalling helpers."""

import math

import numpy as np
import pytest
from skill_world import FIELD, ctx, game, robot, world

from smallsize.skills.ball import ball_view
from smallsize.skills.chip import (
    ChipParams,
    blockers_along,
    chip_trajectory,
    plan_chip,
    plan_header_chip,
)
from smallsize.skills.passing import (
    ReceiverLink,
    ReceiverOffer,
    board,
    choose_receive_point,
    get_offer,
    one_touch_preference,
    pass_speed,
    pass_to_shot_angle,
    publish_offer,
    single_offer,
)
from smallsize.skills.restart import double_touch_forbidden, keep_away, note_restart_kick
from smallsize.strategy.play import Region
from smallsize.tactics.signals import PassPlan
from smallsize.world.game_state import Phase

# ----- chips ---------------------------------------------------------------------------------


def test_a_chip_clears_a_blocker_and_rolls_to_the_receiver():
    plan = plan_chip(2.5, FIELD.ball_model, FIELD.chip_model, clear_at=(0.5,))
    assert plan is not None and not plan.in_flight_at_target
    traj = chip_trajectory(plan.speed, plan.angle_deg, FIELD.ball_model, FIELD.chip_model)
    for s in (0.39, 0.5, 0.61):  # over the whole blocking robot
        assert float(traj.position(traj.time_at_distance(s))[2]) > ChipParams().clear_height
    assert plan.arrival_speed <= ChipParams().max_arrival
    assert plan.speed <= 3.0


def test_no_chip_reaches_beyond_the_kickers_strength():
    assert plan_chip(8.0, FIELD.ball_model, FIELD.chip_model) is None


def test_a_header_chip_comes_down_through_half_height_at_the_receiver():
    plan = plan_header_chip(0.7)
    assert plan is not None and plan.speed <= 3.0
    traj = chip_trajectory(plan.speed, plan.angle_deg, FIELD.ball_model, FIELD.chip_model)
    t = traj.time_at_distance(0.7)
    assert float(traj.position(t)[2]) == pytest.approx(0.075, abs=0.005)
    assert float(traj.velocity(t)[2]) < 0  # on the way down
    assert plan_header_chip(3.0) is None  # too far for a 3 m/s chip


def test_blockers_are_the_opponents_near_the_line():
    w = world(theirs=[robot(0, (1.0, 0.1)), robot(1, (1.5, 0.6)), robot(2, (-1.0, 0.0))])
    assert blockers_along(w, (0, 0), (3, 0)) == pytest.approx([1.0])


# ----- double touch ---------------------------------------------------------------------------


def test_the_restart_kicker_may_not_touch_until_someone_else_did():
    shared = {}
    w = world(ball=(1.0, 0.0), ours=[robot(0, (0.5, 0.0)), robot(1, (3.0, 0.0))])
    c = ctx(w, shared=shared)
    note_restart_kick(c, 0, (0.9, 0.0))
    c1 = ctx(
        world(ball=(1.0, 0.0), t=0.5, ours=[robot(0, (0.5, 0)), robot(1, (3, 0))]), shared=shared
    )
    assert double_touch_forbidden(c1, 0) and not double_touch_forbidden(c1, 1)
    # Our other robot touches the ball: the ban is over.
    c2 = ctx(
        world(ball=(2.9, 0.0), t=1.0, ours=[robot(0, (0.5, 0)), robot(1, (3.0, 0))]), shared=shared
    )
    assert not double_touch_forbidden(c2, 0)
    assert "restart_kicker" not in shared


def test_a_stoppage_ends_the_ban():
    shared = {}
    w = world(ball=(1.0, 0.0), ours=[robot(0, (0.5, 0.0))])
    note_restart_kick(ctx(w, shared=shared), 0, (1.0, 0.0))
    assert not double_touch_forbidden(ctx(w, game(Phase.STOP), shared=shared), 0)


def test_a_later_referee_command_ends_the_ban_even_unasked_during_the_stoppage():
    # Nobody asked during the STOP that followed our kick: the next restart's command counter
    # still ends the ban (it used to outlive the stoppage and freeze the kicker for good).
    from dataclasses import replace

    shared = {}
    w = world(ball=(1.0, 0.0), ours=[robot(0, (0.5, 0.0))])
    note_restart_kick(ctx(w, shared=shared), 0, (1.0, 0.0))
    assert double_touch_forbidden(ctx(w, game(), shared=shared), 0)
    later = replace(game(), command_counter=game().command_counter + 2)
    assert not double_touch_forbidden(ctx(w, later, shared=shared), 0)
    assert "restart_kicker" not in shared


def test_keep_away_backs_off_and_steps_off_a_rebound():
    r = robot(0, (0.8, 0.0), 0.0)
    w = world(ball=(1.0, 0.0), ours=[r])
    out = keep_away(ctx(w), r, ball_view(w))
    assert math.hypot(out.pos[0] - 1.0, out.pos[1]) >= 0.35 - 1e-9 and out.avoid_ball
    w = world(ball=(2.0, 0.0), ball_vel=(-3.0, 0.0), ours=[r])  # coming back at us
    out = keep_away(ctx(w), r, ball_view(w))
    assert abs(out.pos[1]) > 0.2


# ----- signalling ----------------------------------------------------------------------------


def test_offers_are_published_read_and_expire():
    shared = {}
    c = ctx(world(t=1.0), shared=shared)
    publish_offer(c, ReceiverOffer(3, (2.0, 1.0), "one_touch", 1.0))
    assert get_offer(c, 3).kind == "one_touch"
    assert single_offer(c).receiver_id == 3
    late = ctx(world(t=2.0), shared=shared)
    assert get_offer(late, 3) is None


def test_receiver_link_sees_the_kick_on_the_board_or_coming_at_it():
    shared = {}
    r = robot(3, (3.0, 0.0), math.pi)
    c = ctx(world(ball=(0.0, 0.0), ours=[r]), shared=shared)
    link = ReceiverLink("flat")
    assert not link.kicked(c, r, ball_view(c.world))
    board(c).announce(PassPlan(1, 3, (2.9, 0.0), "flat", 3.0, 2.0, 0.0))
    link.set_ready(c, 3, True)
    assert board(c).for_receiver(3).receiver_ready
    board(c).kicked(1, 0.5)
    c = ctx(world(ball=(0.0, 0.0), ours=[r], t=0.6), shared=shared)
    assert link.kicked(c, r, ball_view(c.world))
    # Without a board: a fast ball coming straight at the receiver.
    w = world(ball=(1.0, 0.0), ball_vel=(2.0, 0.0), ours=[r])
    assert ReceiverLink("flat").kicked(ctx(w), r, ball_view(w))


def test_pass_speed_and_the_one_touch_preference():
    slow = pass_speed(3.0, "flat", FIELD.ball_model)
    fast = pass_speed(3.0, "one_touch", FIELD.ball_model)
    assert 1.2 <= slow < fast <= 4.5
    assert one_touch_preference(0.0) == 0.0
    assert one_touch_preference(math.radians(60)) == 1.0
    assert one_touch_preference(math.radians(150)) == 0.0
    # The pass-to-shot angle is measured back toward the passer.
    assert math.degrees(pass_to_shot_angle((0, 0), (1, 0), (1, 1))) == pytest.approx(90.0)
    assert math.degrees(pass_to_shot_angle((0, 0), (1, 0), (0, 0.0))) == pytest.approx(0.0)


def test_the_receive_point_is_legal_inside_its_region_and_sticky():
    r = robot(2, (2.5, 0.5), math.pi)
    w = world(ball=(0.0, 0.0), ours=[r], theirs=[robot(0, (4.4, 0.0))])
    c = ctx(w)
    region = Region("rect", (2.0, -1.0, 3.2, 1.0))
    bounds = region.resolve((0.0, 0.0), FIELD.half_length, FIELD.half_width)
    p = choose_receive_point(c, r, bounds, "flat")
    assert 2.0 - 1e-9 <= p[0] <= 3.2 + 1e-9 and -1.0 - 1e-9 <= p[1] <= 1.0 + 1e-9
    again = choose_receive_point(c, r, bounds, "flat", previous=p)
    assert np.allclose(again, p)
    given = ctx(w, shared={"pass_points": {2: (2.2, -0.4)}})
    assert np.allclose(choose_receive_point(given, r, bounds, "flat"), (2.2, -0.4))


def test_a_restart_put_in_play_unnoticed_bans_the_robot_that_was_at_the_ball():
    from smallsize.skills.restart import infer_restart_kick

    shared = {}
    ours = [robot(0, (0.95, 0.0)), robot(1, (3.0, 0.0))]
    # The restart's time ran out with the kicker lined up at a ball at rest: no ban.
    resting = ctx(world(ball=(1.05, 0.0), ours=ours), game(), shared=shared)
    assert infer_restart_kick(resting) is None and "restart_kicker" not in shared
    w = world(ball=(1.05, 0.0), ball_vel=(0.5, 0.0), ours=ours)
    c = ctx(w, game(), shared=shared)
    assert infer_restart_kick(c) == 0  # robot 0 nudged the ball into play
    assert double_touch_forbidden(c, 0) and not double_touch_forbidden(c, 1)
    # Nobody near the ball (the restart's time ran out): nobody is banned.
    shared.clear()
    far = ctx(
        world(ball=(1.0, 0.0), ball_vel=(0.5, 0.0), ours=[robot(1, (3.0, 0.0))]),
        game(),
        shared=shared,
    )
    assert infer_restart_kick(far) is None and "restart_kicker" not in shared
