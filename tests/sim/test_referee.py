"""Auto-referee match flow: start, goals, ball out, placement, free kicks, halves, odd input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_referee_support import (
    BLUE,
    DT,
    YELLOW,
    GameEvent,
    Ref,
    TouchKind,
    World,
    playing_world,
    standard_world,
)

from smallsize.geom import FieldGeometry
from smallsize.sim.referee import AutoReferee, RefereeConfig
from smallsize.sim.truth import BallTouch, RobotCrash, SimTruth

A = FieldGeometry.division_a()


def other(team: int) -> int:
    return BLUE if team == YELLOW else YELLOW


def command_times(w: World) -> list[tuple[float, int]]:
    return [((i + 1) * DT, u.message.command) for i, u in enumerate(w.updates) if u.command_changed]


# ----- start of the match -------------------------------------------------------------------


def test_start_flow_halt_stop_kickoff_normal_start_then_ball_in_play():
    defaults = RefereeConfig()
    w = standard_world(
        halt_time_s=defaults.halt_time_s, kickoff_prepare_s=defaults.kickoff_prepare_s
    )
    first = w.step()
    assert first.command_changed
    assert first.message.stage == Ref.NORMAL_FIRST_HALF_PRE
    assert first.message.command == Ref.HALT
    assert first.message.next_command == Ref.PREPARE_KICKOFF_YELLOW
    assert first.message.stage_time_left == 0

    w.until_command(Ref.STOP)
    t_stop = w.t
    assert t_stop == pytest.approx(1.0, abs=2 * DT)  # after 1 s of HALT
    assert w.msg.stage == Ref.NORMAL_FIRST_HALF_PRE
    assert w.msg.next_command == Ref.PREPARE_KICKOFF_YELLOW

    prep = w.until_command(Ref.PREPARE_KICKOFF_YELLOW)
    t_prep = w.t
    assert t_prep - t_stop == pytest.approx(2.0, abs=2 * DT)
    assert prep.ball_teleport == (0.0, 0.0)
    assert w.msg.next_command == Ref.NORMAL_START

    start = w.until_command(Ref.NORMAL_START)
    assert w.t - t_prep == pytest.approx(3.0, abs=2 * DT)
    assert start.message.stage == Ref.NORMAL_FIRST_HALF
    assert start.message.stage_time_left == 300_000_000
    assert start.message.current_action_time_remaining == 10_000_000
    assert not start.message.HasField("next_command")
    assert [c for _, c in command_times(w)] == [
        Ref.HALT,
        Ref.STOP,
        Ref.PREPARE_KICKOFF_YELLOW,
        Ref.NORMAL_START,
    ]
    assert w.ref.state.command_counter == 3

    # The clock runs after NORMAL_START; the ball is not in play until it moves 5 cm.
    w.run(1.0)
    assert not w.ref.state.ball_in_play
    assert w.msg.stage_time_left == pytest.approx(299_000_000, abs=2 * DT * 1e6)
    assert w.msg.current_action_time_remaining == pytest.approx(9_000_000, abs=2 * DT * 1e6)
    w.place_ball(0.04, 0.0)
    w.step()
    assert not w.ref.state.ball_in_play
    w.place_ball(0.06, 0.0)
    w.step()
    assert w.ref.state.ball_in_play
    assert w.command == Ref.NORMAL_START  # running play keeps the command (GC)


def test_kickoff_becomes_in_play_after_10_s_without_a_touch():
    w = standard_world()
    w.start_game()
    w.run(9.8)
    assert not w.ref.state.ball_in_play
    w.run(0.4)
    assert w.ref.state.ball_in_play
    assert w.msg.current_action_time_remaining < 0


def test_kickoff_waits_for_robots_in_their_own_half():
    w = standard_world()
    w.bot(BLUE, 2).pos[:] = (3.0, 1.0)  # blue defends -x: this robot is in the wrong half
    w.until_command(Ref.PREPARE_KICKOFF_YELLOW)
    t0 = w.t
    w.run(5.0)
    assert w.command == Ref.PREPARE_KICKOFF_YELLOW  # not ready: waits
    w.bot(BLUE, 2).pos[:] = (-3.0, 1.0)
    w.step()
    assert w.command == Ref.NORMAL_START
    assert w.t - t0 < 6.0


def test_auto_continue_off_waits_for_proceed():
    w = standard_world(auto_continue=False)
    w.run(5.0)
    assert w.command == Ref.HALT
    w.ref.proceed()
    w.step()
    assert w.command == Ref.STOP
    w.run(5.0)
    assert w.command == Ref.STOP
    w.ref.proceed()
    u = w.step()
    assert w.command == Ref.PREPARE_KICKOFF_YELLOW and u.ball_teleport == (0.0, 0.0)
    w.ref.proceed()
    w.step()
    assert w.command == Ref.NORMAL_START


# ----- goals -------------------------------------------------------------------------------


def shoot_at_goal(w: World, scorer: int, z: float = 0.0215, y: float = 0.2) -> None:
    """The scorer's robot 2 kicks from 1 m in front of the opponent goal, straight at it."""
    attack = -w.ref.own_goal_sign(scorer)  # the x side of the goal the scorer attacks
    gx = attack * A.half_length
    w.place_ball(gx - attack * 1.0, y, z)
    w.kick(scorer, 2, (attack * 4.0, 0.0, 0.0))


@pytest.mark.parametrize("blue_positive", [False, True])
@pytest.mark.parametrize("scorer", [YELLOW, BLUE])
def test_goal_counts_for_the_attacking_team_and_restarts_with_kickoff(blue_positive, scorer):
    w = playing_world(blue_team_on_positive_half=blue_positive)
    shoot_at_goal(w, scorer)
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    kinds = w.event_types()
    assert kinds[-2:] == [GameEvent.POSSIBLE_GOAL, GameEvent.GOAL]
    goal = w.events[-1].goal
    assert goal.by_team == scorer and goal.kicking_team == scorer and goal.kicking_bot == 2
    # the crossing point is on the goal line (the ball fully over it), between the posts
    assert abs(goal.location.x) == pytest.approx(A.half_length + A.ball_radius, abs=1e-3)
    assert abs(goal.location.y - 0.2) < 1e-3
    team_info = {YELLOW: w.msg.yellow, BLUE: w.msg.blue}
    assert team_info[scorer].score == 1 and team_info[other(scorer)].score == 0
    conceding = other(scorer)
    kickoff = Ref.PREPARE_KICKOFF_YELLOW if conceding == YELLOW else Ref.PREPARE_KICKOFF_BLUE
    assert w.msg.next_command == kickoff
    assert [e.type for e in w.msg.game_events][-2:] == [GameEvent.POSSIBLE_GOAL, GameEvent.GOAL]
    # the match clock is stopped during STOP
    left = w.msg.stage_time_left
    w.run(1.0)
    assert w.msg.stage_time_left == left
    u = w.until_command(kickoff, 5.0)
    assert u.ball_teleport == (0.0, 0.0)
    w.until_command(Ref.NORMAL_START, 15.0)
    assert len(w.msg.game_events) == 0  # cleared when play resumes (GC)


def test_goal_above_the_crossbar_is_a_goal_kick():
    w = playing_world()
    shoot_at_goal(w, YELLOW, z=0.3)
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    assert GameEvent.GOAL not in w.event_types()
    assert GameEvent.POSSIBLE_GOAL not in w.event_types()
    assert w.events[-1].type == GameEvent.BALL_LEFT_FIELD_GOAL_LINE
    assert w.msg.yellow.score == 0
    assert w.msg.next_command == Ref.DIRECT_FREE_BLUE  # goal kick for the defenders


def test_goal_outside_the_posts_is_not_a_goal():
    w = playing_world()
    shoot_at_goal(w, YELLOW, y=1.0)  # goal width 1.8 m: the posts are at |y| = 0.9
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    assert w.events[-1].type == GameEvent.BALL_LEFT_FIELD_GOAL_LINE
    assert w.msg.yellow.score == 0


@pytest.mark.parametrize(("peak", "counts"), [(0.25, False), (0.14, True)])
def test_chip_above_015_m_by_the_scorer_cannot_score(peak, counts):
    w = playing_world()
    attack = -w.ref.own_goal_sign(YELLOW)
    w.place_ball(attack * (A.half_length - 2.0), 0.0)
    w.kick(YELLOW, 2, (attack * 4.0, 0.0, 0.0), TouchKind.CHIP)
    w.ball[2] = peak  # the chip's apex
    w.step()
    w.ball[2] = 0.0215
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    kinds = w.event_types()
    assert GameEvent.POSSIBLE_GOAL in kinds
    if counts:
        assert kinds[-1] == GameEvent.GOAL and w.msg.yellow.score == 1
    else:
        assert kinds[-1] == GameEvent.INVALID_GOAL and w.msg.yellow.score == 0
        assert w.events[-1].invalid_goal.max_ball_height == pytest.approx(peak)
        assert w.msg.next_command == Ref.DIRECT_FREE_BLUE  # restarts as a goal kick


def test_goal_after_a_recent_non_stopping_foul_is_invalid():
    w = playing_world()
    iy, ib = w.index(YELLOW, 2), w.index(BLUE, 2)
    crash = RobotCrash(iy, ib, 2.5, 2.5, 0.2, (0.0, -2.0))
    w.step(crashes=[crash])
    assert GameEvent.BOT_CRASH_UNIQUE in w.event_types()
    shoot_at_goal(w, YELLOW)
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    assert w.events[-1].type == GameEvent.INVALID_GOAL
    assert w.msg.yellow.score == 0


# ----- ball out ----------------------------------------------------------------------------


def out_over_touch_line(w: World, x: float = 2.0, by: tuple[int, int] = (YELLOW, 2)) -> None:
    w.place_ball(x, w.field.half_width - 0.2)
    w.kick(*by, (0.0, 2.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    w.ball_vel[:] = 0.0  # it stops just outside (short of the wall)


def test_touch_line_out_auto_placement_free_kick_for_the_opponent():
    w = playing_world(placement="auto")
    out_over_touch_line(w)
    out = w.events_of(GameEvent.BALL_LEFT_FIELD_TOUCH_LINE)[-1].ball_left_field_touch_line
    assert out.by_team == YELLOW and out.by_bot == 2
    assert out.location.y == pytest.approx(A.half_width + A.ball_radius, abs=1e-3)
    assert w.msg.next_command == Ref.DIRECT_FREE_BLUE
    u = w.step()  # the referee places at once
    assert u.ball_teleport == pytest.approx((2.0, A.half_width - 0.2))
    t_stop = w.t
    w.until_command(Ref.DIRECT_FREE_BLUE, 5.0)
    assert w.t - t_stop >= w.config.prepare_time_s - 2 * DT
    assert Ref.BALL_PLACEMENT_BLUE not in [c for _, c in command_times(w)]
    assert w.msg.current_action_time_remaining == 5_000_000


def test_touch_line_spot_keeps_02_m_from_the_goal_line():
    w = playing_world(placement="auto")
    out_over_touch_line(w, x=5.95)
    u = w.step()
    assert u.ball_teleport == pytest.approx((A.half_length - 0.2, A.half_width - 0.2))


def test_touch_line_out_team_placement_then_free_kick_at_once():
    w = playing_world()
    out_over_touch_line(w)
    u = w.until_command(Ref.BALL_PLACEMENT_BLUE, 5.0)
    assert u.message.designated_position.x == pytest.approx(2000.0)
    assert u.message.designated_position.y == pytest.approx(4300.0)
    assert u.message.next_command == Ref.DIRECT_FREE_BLUE
    assert u.message.current_action_time_remaining == 30_000_000
    w.run(3.0)  # the ball lies outside: nothing happens
    assert w.command == Ref.BALL_PLACEMENT_BLUE
    w.place_ball(2.1, 4.25)  # placed within 0.15 m, no robot near
    u = w.step()
    assert w.events[-1].type == GameEvent.PLACEMENT_SUCCEEDED
    assert w.events[-1].placement_succeeded.by_team == BLUE
    assert u.message.command == Ref.DIRECT_FREE_BLUE  # the placer kicks: at once (GC)
    assert not u.message.HasField("designated_position")


def test_placement_waits_for_the_placer_to_leave_the_ball():
    w = playing_world()
    out_over_touch_line(w)
    w.until_command(Ref.BALL_PLACEMENT_BLUE, 5.0)
    w.place_ball(2.0, 4.3)
    w.bot(BLUE, 2).pos[:] = (2.0, 4.3 - 0.12)  # still holding the ball (edge 0.03 m)
    w.run(1.0)
    assert w.command == Ref.BALL_PLACEMENT_BLUE
    w.bot(BLUE, 2).pos[:] = (2.0, 4.3 - 0.16)  # edge 0.07 m away
    w.step()
    assert w.command == Ref.DIRECT_FREE_BLUE


@pytest.mark.parametrize(
    ("toucher", "y", "kick_for", "spot"),
    [
        (YELLOW, 2.5, BLUE, (-(6.0 - 1.0), 4.3)),  # attacker touched last: goal kick
        (BLUE, -2.5, YELLOW, (-(6.0 - 0.2), -4.3)),  # defender touched last: corner
    ],
)
def test_goal_line_out_goal_kick_and_corner_spots(toucher, y, kick_for, spot):
    w = playing_world(placement="auto")  # blue defends the goal at -x
    w.place_ball(-5.5, y)
    w.kick(toucher, 2, (-3.0, 0.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    ev = w.events[-1]
    assert ev.type == GameEvent.BALL_LEFT_FIELD_GOAL_LINE
    assert ev.ball_left_field_goal_line.by_team == toucher
    free = Ref.DIRECT_FREE_YELLOW if kick_for == YELLOW else Ref.DIRECT_FREE_BLUE
    assert w.msg.next_command == free
    u = w.step()
    assert u.ball_teleport == pytest.approx(spot)


def test_aimless_kick_in_division_b_only():
    for division, expected in (("B", GameEvent.AIMLESS_KICK), ("A", None)):
        w = playing_world(division, placement="auto")
        half = w.field.half_length
        w.place_ball(1.0, 1.0)  # yellow's own half (yellow defends +x)
        w.kick(YELLOW, 2, (-6.0, 0.0, 0.0))
        w.run_until(lambda u: u.message.command == Ref.STOP, 3.0)
        assert abs(w.ball[0]) > half
        if expected is None:
            assert w.events[-1].type == GameEvent.BALL_LEFT_FIELD_GOAL_LINE
            assert w.msg.next_command == Ref.DIRECT_FREE_BLUE
        else:
            ev = w.events[-1]
            assert ev.type == GameEvent.AIMLESS_KICK
            assert ev.aimless_kick.kick_location.x == pytest.approx(1.0, abs=0.15)
            assert w.msg.next_command == Ref.DIRECT_FREE_BLUE
            u = w.step()
            assert u.ball_teleport == pytest.approx((1.0, 1.0), abs=0.15)


# ----- placement failure -------------------------------------------------------------------


def test_placement_failure_div_a_swaps_the_kick_then_the_referee_places():
    w = playing_world()
    out_over_touch_line(w)
    w.until_command(Ref.BALL_PLACEMENT_BLUE, 5.0)
    t0 = w.t
    w.until_command(Ref.STOP, 31.0)
    assert w.t - t0 == pytest.approx(30.0, abs=2 * DT)
    failed = w.events[-1]
    assert failed.type == GameEvent.PLACEMENT_FAILED and failed.placement_failed.by_team == BLUE
    assert w.msg.blue.ball_placement_failures == 1
    assert w.msg.next_command == Ref.DIRECT_FREE_YELLOW  # Div A ball-out: the kick swaps
    w.until_command(Ref.BALL_PLACEMENT_YELLOW, 5.0)
    w.until_command(Ref.STOP, 31.0)
    assert w.events[-1].placement_failed.by_team == YELLOW
    assert w.msg.next_command == Ref.DIRECT_FREE_BLUE  # both failed: the original kick stands
    u = w.step()
    assert u.ball_teleport == pytest.approx((2.0, 4.3))  # and the referee places
    w.until_command(Ref.DIRECT_FREE_BLUE, 5.0)


def test_placement_failure_div_b_keeps_the_kick_and_success_lowers_the_counter():
    w = playing_world("B")
    out_over_touch_line(w, x=1.0, by=(YELLOW, 2))
    target = (1.0, w.field.half_width - 0.2)
    w.until_command(Ref.BALL_PLACEMENT_BLUE, 5.0)
    w.until_command(Ref.STOP, 31.0)
    assert w.msg.blue.ball_placement_failures == 1
    assert w.msg.next_command == Ref.DIRECT_FREE_BLUE  # no swap in Div B
    w.until_command(Ref.BALL_PLACEMENT_YELLOW, 5.0)  # the other team places
    w.place_ball(*target)
    w.step()
    assert w.events[-1].type == GameEvent.PLACEMENT_SUCCEEDED
    assert w.command == Ref.STOP  # the placer does not kick: STOP, then the free kick
    w.until_command(Ref.DIRECT_FREE_BLUE, 5.0)
    # a later successful placement by blue takes its failure counter back down
    w.kick(BLUE, 2, (0.0, 0.0, 0.0))
    out_over_touch_line(w, x=1.0, by=(YELLOW, 2))
    w.until_command(Ref.BALL_PLACEMENT_BLUE, 5.0)
    w.place_ball(*target)
    w.step()
    assert w.msg.blue.ball_placement_failures == 0


def test_team_that_cannot_place_gets_the_referee_to_place():
    w = playing_world(blue_can_place_ball=False, yellow_can_place_ball=False)
    out_over_touch_line(w)
    u = w.step()
    assert u.ball_teleport == pytest.approx((2.0, 4.3))
    assert not w.msg.blue.can_place_ball
    w.until_command(Ref.DIRECT_FREE_BLUE, 5.0)


# ----- free kicks --------------------------------------------------------------------------


@pytest.mark.parametrize(("division", "limit"), [("A", 5.0), ("B", 10.0)])
def test_free_kick_in_play_after_timeout_then_no_progress_force_start(division, limit):
    w = playing_world(division, placement="auto")
    out_over_touch_line(w, x=1.0)
    w.until_command(Ref.DIRECT_FREE_BLUE, 5.0)
    assert w.msg.current_action_time_remaining == int(limit * 1e6)
    w.run(limit - 0.2)
    assert not w.ref.state.ball_in_play
    w.run(0.4)
    assert w.ref.state.ball_in_play and w.command == Ref.DIRECT_FREE_BLUE
    t_play = w.t
    w.until_command(Ref.STOP, limit + 1.0)  # the ball never moves: no progress
    assert w.events[-1].type == GameEvent.NO_PROGRESS_IN_GAME
    assert w.t - t_play == pytest.approx(limit, abs=0.5)
    assert w.msg.next_command == Ref.FORCE_START
    assert w.msg.blue.foul_counter == 0 and w.msg.yellow.foul_counter == 0
    w.until_command(Ref.FORCE_START, 5.0)
    assert w.ref.state.ball_in_play


def test_free_kick_ball_in_play_after_5_cm():
    w = playing_world(placement="auto")
    out_over_touch_line(w)
    w.until_command(Ref.DIRECT_FREE_BLUE, 5.0)
    w.run(0.5)
    w.bot(BLUE, 2).pos[:] = (2.0, 4.3 - 0.11)
    w.kick(BLUE, 2, (0.0, -1.0, 0.0))  # 1.7 cm per frame
    w.step()
    w.step()
    assert not w.ref.state.ball_in_play
    w.step()
    assert w.ref.state.ball_in_play


# ----- halves ------------------------------------------------------------------------------


def mirror_robots(w: World) -> None:
    for b in w.bots:
        b.pos[0] = -b.pos[0]


def test_half_time_swaps_sides_and_gives_the_kickoff_to_the_other_team():
    w = playing_world(half_duration_s=3.0, half_time_s=2.0)
    assert w.msg.stage == Ref.NORMAL_FIRST_HALF
    left = w.msg.stage_time_left
    w.ball_vel[:] = (0.3, 0.0, 0.0)  # keep progress so no NO_PROGRESS stop
    u = w.run_until(lambda u: u.message.stage == Ref.NORMAL_HALF_TIME, 4.0)
    assert left / 1e6 <= 3.0
    assert u.message.command == Ref.STOP  # the teams change sides during the break
    assert u.message.blue_team_on_positive_half is True  # swapped
    assert u.message.next_command == Ref.PREPARE_KICKOFF_BLUE  # yellow kicked off the 1st half
    assert u.message.stage_time_left == pytest.approx(2_000_000, abs=DT * 1e6 + 1)
    mirror_robots(w)
    w.ball_vel[:] = 0.0
    w.run(1.0)
    assert w.msg.stage == Ref.NORMAL_HALF_TIME
    assert w.msg.stage_time_left == pytest.approx(1_000_000, abs=2 * DT * 1e6)
    w.run_until(lambda u: u.message.stage == Ref.NORMAL_SECOND_HALF_PRE, 2.0)
    assert w.command == Ref.HALT and w.msg.stage_time_left == 0
    u = w.until_command(Ref.PREPARE_KICKOFF_BLUE, 5.0)
    assert u.ball_teleport == (0.0, 0.0)
    w.until_command(Ref.NORMAL_START, 5.0)
    assert w.msg.stage == Ref.NORMAL_SECOND_HALF
    assert w.msg.stage_time_left == 3_000_000
    assert w.ref.own_goal_sign(BLUE) == 1.0
    w.bot(BLUE, 1).pos[:] = (0.11, 0.0)
    w.kick(BLUE, 1, (0.0, 0.3, 0.0))
    u = w.run_until(lambda u: u.message.stage == Ref.POST_GAME, 4.0)
    assert u.message.command == Ref.HALT
    w.run(3.0)
    assert w.msg.stage == Ref.POST_GAME and w.command == Ref.HALT


def test_mercy_rule_ends_the_match():
    w = playing_world()
    for _ in range(10):
        shoot_at_goal(w, YELLOW)
        w.run_until(lambda u: u.message.command in (Ref.STOP, Ref.HALT), 2.0)
        if w.msg.stage == Ref.POST_GAME:
            break
        w.until_command(Ref.NORMAL_START, 30.0)
    assert w.msg.yellow.score == 10
    assert w.msg.stage == Ref.POST_GAME and w.command == Ref.HALT
    assert w.msg.yellow.foul_counter == 0


# ----- messages and robustness -------------------------------------------------------------


def test_every_message_is_complete_and_timestamps_follow_truth_time():
    w = playing_world(start_unix_us=1_000_000_000)
    for u in w.updates:  # World.step already checked IsInitialized and serialization
        assert u.message.yellow.timeouts == 4 and u.message.blue.timeout_time == 300_000_000
    assert w.msg.packet_timestamp == 1_000_000_000 + round(w.t * 1e6)
    decoded = Ref.FromString(w.msg.SerializeToString())
    assert decoded == w.msg


def test_same_input_gives_the_same_messages():
    def run() -> list[bytes]:
        w = playing_world()
        out_over_touch_line(w)
        w.run(3.0)
        return [u.message.SerializeToString() for u in w.updates]

    assert run() == run()


def truth_of(t: float, **kw) -> SimTruth:
    base = dict(
        t=t,
        frame=0,
        ball_pos=np.array([0.0, 0.0, 0.0215]),
        ball_vel=np.zeros(3),
        robot_team=np.array([YELLOW, BLUE]),
        robot_id=np.array([0, 0]),
        robot_present=np.array([True, True]),
        robot_pos=np.array([[1.0, 0.0], [-1.0, 0.0]]),
        robot_heading=np.zeros(2),
        robot_vel=np.zeros((2, 2)),
        robot_omega=np.zeros(2),
        robot_dribbling=np.zeros(2, bool),
    )
    base.update(kw)
    return SimTruth(**base)


def test_odd_input_never_raises():
    ref = AutoReferee(A, RefereeConfig())
    odd = [
        truth_of(0.0),
        truth_of(0.1, ball_pos=np.array([np.nan, 0.0, 0.0])),
        truth_of(0.05),  # time going backwards
        truth_of(float("nan")),
        truth_of(0.2, robot_pos=np.array([[np.nan, 0.0], [1.0, 2.0]])),
        truth_of(0.3, robot_team=np.array([YELLOW, BLUE, BLUE])),  # inconsistent arrays
        truth_of(0.4, robot_team=np.array([7, 9])),  # unknown teams
        truth_of(0.5, ball_pos=np.array([1.0])),
        truth_of(0.6, touches=(BallTouch(5, 3, TouchKind.KICK, 0.6, 9.0),)),
        truth_of(0.7, crashes=(RobotCrash(0, 11, 3.0, 2.0, 1.0, (0.0, 0.0)),)),
        truth_of(0.8, crashes=(RobotCrash(0, 1, float("nan"), 2.0, 1.0, (0.0, 0.0)),)),
        truth_of(0.9, ball_pos=np.array([1e9, -1e9, 5.0])),
        dataclasses.replace(
            truth_of(1.0),
            robot_team=np.zeros(0, int),
            robot_id=np.zeros(0, int),
            robot_present=np.zeros(0, bool),
            robot_pos=np.zeros((0, 2)),
            robot_vel=np.zeros((0, 2)),
            robot_heading=np.zeros(0),
            robot_omega=np.zeros(0),
            robot_dribbling=np.zeros(0, bool),
        ),
    ]
    for t in range(40):  # then run through a stretch of ordinary frames
        odd.append(truth_of(1.1 + 0.2 * t))
    for truth in odd:
        u = ref.update(truth)
        assert u.message.IsInitialized()
        u.message.SerializeToString()
    assert ref.internal_errors == 0
    assert ref.state.command in (Ref.PREPARE_KICKOFF_YELLOW, Ref.NORMAL_START, Ref.STOP)


def test_config_is_validated():
    with pytest.raises(ValueError):
        RefereeConfig(division="C")
    with pytest.raises(ValueError):
        RefereeConfig(placement="robots")
    with pytest.raises(ValueError):
        RefereeConfig(first_kickoff_team=0)
