"""Foul detectors and their consequences: each fires in its situation, not in the legal one."""

from __future__ import annotations

import pytest
from test_referee_support import (
    BLUE,
    DT,
    YELLOW,
    GameEvent,
    Ref,
    RobotCrash,
    TouchKind,
    World,
    playing_world,
    standard_world,
)

from smallsize.geom import FieldGeometry

A = FieldGeometry.division_a()
# playing_world / standard_world: blue defends the goal at -x, yellow the one at +x.
BLUE_AREA_FRONT = -(A.half_length - A.penalty_area_depth)  # x = -4.2
RAD = A.max_robot_radius


def free_kick_world(**cfg) -> World:
    """DIRECT_FREE_BLUE at (2.0, 4.3) after yellow kicked the ball over the touch line."""
    w = playing_world(placement="auto", **cfg)
    w.place_ball(2.0, 4.3)
    w.kick(YELLOW, 2, (0.0, 2.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    w.until_command(Ref.DIRECT_FREE_BLUE, 5.0)
    return w


# ----- STOP ----------------------------------------------------------------------------------


@pytest.mark.parametrize(("speed", "expected"), [(2.0, 1), (1.4, 0)])
def test_bot_too_fast_in_stop_once_per_robot_after_grace(speed, expected):
    w = standard_world(prepare_time_s=6.0)  # the kick-off STOP lasts 6 s
    b = w.bot(BLUE, 2)
    b.pos[:] = (-5.0, -3.5)
    b.vel[:] = (speed, 0.0)
    w.until_command(Ref.STOP)
    t_stop = w.t
    w.until_command(Ref.PREPARE_KICKOFF_YELLOW, 8.0)
    evs = w.events_of(GameEvent.BOT_TOO_FAST_IN_STOP)
    assert len(evs) == expected
    if expected:
        e = evs[0].bot_too_fast_in_stop
        assert e.by_team == BLUE and e.by_bot == 2 and e.speed == pytest.approx(speed)
        assert (evs[0].created_timestamp - w.config.start_unix_us) / 1e6 >= t_stop + 2.0 - DT
        assert w.ref.state.blue.fouls_by_robot[2] == 1
        assert w.msg.blue.foul_counter == 1


def test_robot_too_close_to_the_ball_in_stop_after_grace():
    w = standard_world(prepare_time_s=4.0)
    w.bot(YELLOW, 1).pos[:] = (0.3, 0.0)  # 0.21 m from the ball (edge)
    w.bot(BLUE, 1).pos[:] = (-0.7, 0.0)  # 0.61 m: legal
    w.until_command(Ref.STOP)
    t_stop = w.t
    w.run(1.9)
    assert not w.events_of(GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT)
    w.until_command(Ref.PREPARE_KICKOFF_YELLOW, 5.0)
    evs = w.events_of(GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT)
    assert len(evs) == 1  # once per robot per stoppage
    e = evs[0].defender_too_close_to_kick_point
    assert e.by_team == YELLOW and e.by_bot == 1
    assert e.distance == pytest.approx(0.3 - RAD)
    assert w.t - t_stop >= 2.0


@pytest.mark.parametrize(("edge_distance", "fires"), [(0.1, True), (0.3, False)])
def test_attacker_too_close_to_defense_area_in_stop(edge_distance, fires):
    w = standard_world(prepare_time_s=4.0)
    w.bot(YELLOW, 2).pos[:] = (BLUE_AREA_FRONT + RAD + edge_distance, 1.0)
    w.until_command(Ref.PREPARE_KICKOFF_YELLOW, 8.0)
    evs = w.events_of(GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA)
    assert len(evs) == (1 if fires else 0)
    if fires:
        e = evs[0].attacker_too_close_to_defense_area
        assert e.by_team == YELLOW and e.by_bot == 2
        assert e.distance == pytest.approx(edge_distance)
        assert w.msg.yellow.foul_counter == 1


def test_attacker_too_close_at_a_free_kick_stops_and_gives_the_kick_away():
    w = free_kick_world()
    w.bot(BLUE, 2).pos[:] = (-(BLUE_AREA_FRONT + RAD + 0.1), 1.0)  # near yellow's area (+x)
    w.run_until(lambda u: u.message.command == Ref.STOP, 5.0)
    assert w.events[-1].type == GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA
    assert w.events[-1].attacker_too_close_to_defense_area.by_team == BLUE
    assert w.msg.next_command == Ref.DIRECT_FREE_YELLOW


# ----- free kicks ----------------------------------------------------------------------------


@pytest.mark.parametrize(("distance", "fires"), [(0.4, True), (0.7, False)])
def test_defender_too_close_to_kick_point_resets_the_kick_timer(distance, fires):
    w = free_kick_world()
    w.run(1.0)
    assert w.msg.current_action_time_remaining < 4_100_000
    w.bot(YELLOW, 2).pos[:] = (2.0 + distance, 4.3)
    u = w.step()
    evs = w.events_of(GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT)
    if fires:
        assert len(evs) == 1 and evs[0].defender_too_close_to_kick_point.by_team == YELLOW
        assert u.message.current_action_time_remaining == 5_000_000
        assert w.msg.yellow.foul_counter == 1
    else:
        assert not evs
        assert u.message.current_action_time_remaining < 4_100_000


def test_double_touch_after_a_free_kick():
    w = free_kick_world()
    kicker = w.bot(BLUE, 2)
    kicker.pos[:] = (2.0, 4.3 + 0.11)
    w.kick(BLUE, 2, (0.0, -1.0, 0.0))
    w.ball_vel[:] = (0.0, -0.5, 0.0)
    w.run(0.5)  # the ball rolls away: in play, the kicker not touching
    assert w.ref.state.ball_in_play
    kicker.pos[:] = (w.ball[0], w.ball[1] + 0.11)
    w.step(touches=[w.touch(BLUE, 2)])
    assert w.events[-1].type == GameEvent.ATTACKER_DOUBLE_TOUCHED_BALL
    assert w.events[-1].attacker_double_touched_ball.by_team == BLUE
    assert w.command == Ref.STOP
    assert w.msg.next_command == Ref.DIRECT_FREE_YELLOW
    assert w.msg.blue.foul_counter == 0  # not a counted foul
    # the ball stands still near where it was: placement skipped, free kick from there
    w.ball_vel[:] = 0.0
    kicker.pos[:] = (0.0, 0.0)
    w.until_command(Ref.DIRECT_FREE_YELLOW, 5.0)
    assert Ref.BALL_PLACEMENT_YELLOW not in [u.message.command for u in w.updates]


def test_no_double_touch_when_another_robot_touched_in_between():
    w = free_kick_world()
    w.bot(BLUE, 2).pos[:] = (2.0, 4.3 + 0.11)
    w.kick(BLUE, 2, (0.0, -1.0, 0.0))
    w.run(0.3)
    w.step(touches=[w.touch(YELLOW, 2)])
    w.run(0.1)
    w.step(touches=[w.touch(BLUE, 2)])
    assert GameEvent.ATTACKER_DOUBLE_TOUCHED_BALL not in w.event_types()
    assert w.command == Ref.DIRECT_FREE_BLUE


def test_double_touch_by_pushing_the_ball_further_than_5_cm():
    w = free_kick_world()
    w.ball_vel[:] = (0.0, -0.5, 0.0)  # pushed along by a continuous contact
    for _ in range(20):
        w.step(touches=[w.touch(BLUE, 2)])
        if w.command == Ref.STOP:
            break
    assert w.events[-1].type == GameEvent.ATTACKER_DOUBLE_TOUCHED_BALL


# ----- touches in play -----------------------------------------------------------------------


def test_defender_in_own_defense_area_gives_a_penalty_kick():
    w = playing_world(placement="auto")
    w.bot(BLUE, 2).pos[:] = (-5.0, 1.0)  # entirely inside blue's own area
    w.place_ball(-4.9, 1.0)
    w.step(touches=[w.touch(BLUE, 2)])
    assert w.events[-1].type == GameEvent.DEFENDER_IN_DEFENSE_AREA
    assert w.command == Ref.STOP
    assert w.msg.next_command == Ref.PREPARE_PENALTY_YELLOW
    assert w.msg.blue.foul_counter == 0
    u = w.until_command(Ref.PREPARE_PENALTY_YELLOW, 5.0)
    # 8 m from the attacked goal (x = -6): x = +2, in the kicker's own half
    mark = (-A.half_length + A.goal_center_to_penalty_mark, 0.0)
    assert u.ball_teleport == pytest.approx(mark)
    t0 = w.t
    u = w.until_command(Ref.NORMAL_START, 5.0)
    assert w.t - t0 >= w.config.penalty_prepare_s - 1e-9
    assert u.message.current_action_time_remaining == 10_000_000
    # nobody kicks: the penalty fails after 10 s and the defenders get a goal kick
    w.until_command(Ref.STOP, 11.0)
    assert w.events[-1].type == GameEvent.PENALTY_KICK_FAILED
    assert w.msg.next_command == Ref.DIRECT_FREE_BLUE


def test_penalty_goal_counts_even_when_chipped():
    w = playing_world(placement="auto")
    w.bot(BLUE, 2).pos[:] = (-5.0, 1.0)
    w.place_ball(-4.9, 1.0)
    w.step(touches=[w.touch(BLUE, 2)])
    w.until_command(Ref.NORMAL_START, 8.0)
    w.kick(YELLOW, 2, (-6.0, 0.0, 0.0), TouchKind.CHIP)
    w.ball[2] = 0.3
    w.step()
    w.ball[2] = 0.0215
    w.run_until(lambda u: u.message.command == Ref.STOP, 3.0)
    assert w.events[-1].type == GameEvent.GOAL
    assert w.msg.yellow.score == 1
    assert w.msg.next_command == Ref.PREPARE_KICKOFF_BLUE


@pytest.mark.parametrize(
    ("x", "rid"),
    [(-5.0, 0), (BLUE_AREA_FRONT - 0.05, 2)],  # the keeper; a robot only partly inside
)
def test_no_defender_in_defense_area_for_keeper_or_partly_inside(x, rid):
    w = playing_world()
    w.bot(BLUE, rid).pos[:] = (x, 1.0)
    w.place_ball(x + 0.1, 1.0)
    w.step(touches=[w.touch(BLUE, rid)])
    assert GameEvent.DEFENDER_IN_DEFENSE_AREA not in w.event_types()
    assert w.command == Ref.NORMAL_START


@pytest.mark.parametrize(("gap", "fires"), [(-0.05, True), (0.05, True), (0.2, False)])
def test_attacker_touched_ball_in_defense_area_play_on(gap, fires):
    w = playing_world()
    # gap: from the area's front line to the robot's centre (negative: centre inside)
    w.bot(YELLOW, 2).pos[:] = (BLUE_AREA_FRONT + gap, 1.0)
    w.place_ball(BLUE_AREA_FRONT + gap - 0.1, 1.0)
    w.step(touches=[w.touch(YELLOW, 2)])
    evs = w.events_of(GameEvent.ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA)
    assert len(evs) == (1 if fires else 0)
    assert w.command == Ref.NORMAL_START  # play on
    assert w.msg.yellow.foul_counter == (1 if fires else 0)
    if fires:  # held on: not raised again within 2 s
        w.run(1.0, touches=[w.touch(YELLOW, 2)])
        assert len(w.events_of(GameEvent.ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA)) == 1


@pytest.mark.parametrize(
    ("speed", "kind", "fires"),
    [
        (7.0, TouchKind.KICK, True),
        (7.0, TouchKind.CHIP, True),
        (6.0, TouchKind.KICK, False),
    ],
)
def test_bot_kicked_ball_too_fast_play_on(speed, kind, fires):
    w = playing_world()
    w.place_ball(0.0, -1.0)
    w.kick(YELLOW, 2, (0.0, speed, 0.0), kind)
    evs = w.events_of(GameEvent.BOT_KICKED_BALL_TOO_FAST)
    assert len(evs) == (1 if fires else 0)
    if fires:
        e = evs[0].bot_kicked_ball_too_fast
        assert e.by_team == YELLOW and e.initial_ball_speed == pytest.approx(speed)
        assert e.chipped == (kind == TouchKind.CHIP)
    assert w.command == Ref.NORMAL_START
    w.run(0.3)
    assert len(w.events_of(GameEvent.BOT_KICKED_BALL_TOO_FAST)) == (1 if fires else 0)


def test_kick_speed_from_the_ball_velocity_when_the_touch_has_none():
    w = playing_world()
    w.place_ball(0.0, -1.0)
    w.ball_vel[:] = (0.0, 8.0, 0.0)
    w.step(touches=[w.touch(YELLOW, 2, TouchKind.KICK, 0.0)])
    assert w.events_of(GameEvent.BOT_KICKED_BALL_TOO_FAST)


@pytest.mark.parametrize(("distance", "fires"), [(1.2, True), (0.8, False)])
def test_bot_dribbled_ball_too_far(distance, fires):
    w = playing_world()
    b = w.bot(YELLOW, 2)
    b.pos[:] = (0.0, -2.0)
    w.place_ball(-0.1, -2.0)
    b.dribbling = True
    b.vel[:] = (-1.0, 0.0)
    w.ball_vel[:] = (-1.0, 0.0, 0.0)
    w.run(distance + DT)
    b.dribbling = False
    b.vel[:] = 0.0
    w.ball_vel[:] = 0.0
    w.step()
    evs = w.events_of(GameEvent.BOT_DRIBBLED_BALL_TOO_FAR)
    assert len(evs) == (1 if fires else 0)
    if fires:
        e = evs[0].bot_dribbled_ball_too_far
        assert e.by_team == YELLOW and e.start.x == pytest.approx(-0.1, abs=0.02)
        assert w.command == Ref.STOP and w.msg.next_command == Ref.DIRECT_FREE_BLUE
        b.pos[:] = (0.0, -3.0)  # leaves the ball, as STOP requires
        # the free kick is taken from where the dribbling started (team placement)
        u = w.until_command(Ref.BALL_PLACEMENT_BLUE, 5.0)
        assert u.message.designated_position.x == pytest.approx(-100.0, abs=20.0)
        assert u.message.designated_position.y == pytest.approx(-2000.0, abs=1.0)
        assert w.msg.yellow.foul_counter == 1
    else:
        assert w.command == Ref.NORMAL_START


# ----- crashes -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("closing", "speed_y", "speed_b", "kind"),
    [
        (2.2, 2.5, 0.5, GameEvent.BOT_CRASH_UNIQUE),
        (2.0, 1.6, 1.5, GameEvent.BOT_CRASH_DRAWN),
        (1.2, 1.2, 0.0, None),
    ],
)
def test_bot_crash(closing, speed_y, speed_b, kind):
    w = playing_world()
    iy, ib = w.index(YELLOW, 2), w.index(BLUE, 2)
    w.step(crashes=[RobotCrash(iy, ib, closing, speed_y, speed_b, (0.0, -2.0))])
    crash_kinds = (GameEvent.BOT_CRASH_UNIQUE, GameEvent.BOT_CRASH_DRAWN)
    evs = [e for e in w.events if e.type in crash_kinds]
    assert w.command == Ref.NORMAL_START  # play on
    if kind is None:
        assert not evs
        return
    assert [e.type for e in evs] == [kind]
    if kind == GameEvent.BOT_CRASH_UNIQUE:
        e = evs[0].bot_crash_unique
        assert e.by_team == YELLOW and e.violator == 2 and e.victim == 2
        assert (w.msg.yellow.foul_counter, w.msg.blue.foul_counter) == (1, 0)
    else:
        assert (w.msg.yellow.foul_counter, w.msg.blue.foul_counter) == (1, 1)


def test_crash_between_teammates_is_no_foul_and_contact_is_reported_once():
    w = playing_world()
    i1, i2, ib = w.index(YELLOW, 1), w.index(YELLOW, 2), w.index(BLUE, 2)
    w.step(crashes=[RobotCrash(i1, i2, 3.0, 3.0, 0.0, (0.0, 0.0))])
    assert not w.events_of(GameEvent.BOT_CRASH_UNIQUE)
    crash = RobotCrash(i2, ib, 3.0, 3.0, 0.0, (0.0, 0.0))
    w.run(1.0, crashes=[crash])  # the same contact, frame after frame
    assert len(w.events_of(GameEvent.BOT_CRASH_UNIQUE)) == 1


# ----- cards ---------------------------------------------------------------------------------


def test_third_foul_gives_a_yellow_card_that_runs_only_in_play():
    w = playing_world()
    iy, ib = w.index(YELLOW, 2), w.index(BLUE, 2)
    for k in range(3):
        w.step(crashes=[RobotCrash(iy, ib, 2.5, 2.5, 0.2, (0.0, -2.0))])
        if k < 2:
            assert w.msg.yellow.yellow_cards == 0
            w.step()  # the contact ends: the next one is a new foul
    multiple = w.events_of(GameEvent.MULTIPLE_FOULS)
    assert len(multiple) == 1 and multiple[0].multiple_fouls.by_team == YELLOW
    assert len(multiple[0].multiple_fouls.caused_game_events) == 3
    info = w.msg.yellow
    assert info.foul_counter == 3 and info.yellow_cards == 1
    assert list(info.yellow_card_times) == [120_000_000]
    assert info.max_allowed_bots == 10 and w.msg.blue.max_allowed_bots == 11
    assert w.ref.state.yellow.fouls_by_robot[2] == 3
    w.run(1.0)
    assert w.msg.yellow.yellow_card_times[0] == pytest.approx(119_000_000, abs=2 * DT * 1e6)
    # stopped clock: the card does not run during STOP
    w.place_ball(2.0, 4.3)
    w.kick(YELLOW, 2, (0.0, 2.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    left = w.msg.yellow.yellow_card_times[0]
    w.run(1.0)
    assert w.msg.yellow.yellow_card_times[0] == left


def test_card_expires_after_its_playing_time():
    w = playing_world(yellow_card_s=1.0)
    iy, ib = w.index(YELLOW, 2), w.index(BLUE, 2)
    for _ in range(3):
        w.step(crashes=[RobotCrash(iy, ib, 2.5, 2.5, 0.2, (0.0, -2.0))])
        w.step()
    assert w.msg.yellow.max_allowed_bots == 10
    w.ball_vel[:] = (0.0, -0.2, 0.0)  # progress, so play goes on
    w.run(1.2)
    assert len(w.msg.yellow.yellow_card_times) == 0
    assert w.msg.yellow.max_allowed_bots == 11
    assert w.msg.yellow.yellow_cards == 1


# ----- other rules ---------------------------------------------------------------------------


def test_no_progress_leads_to_force_start():
    w = playing_world()
    w.run(4.5)
    assert w.command == Ref.NORMAL_START
    w.until_command(Ref.STOP, 1.0)
    assert w.events[-1].type == GameEvent.NO_PROGRESS_IN_GAME
    assert w.msg.next_command == Ref.FORCE_START
    w.until_command(Ref.FORCE_START, 5.0)


def test_keeper_held_ball_in_the_defense_area():
    w = playing_world(placement="auto")
    w.place_ball(-4.6, 0.5)  # in blue's area, held still
    w.until_command(Ref.STOP, 6.0)
    e = w.events[-1]
    assert e.type == GameEvent.KEEPER_HELD_BALL and e.keeper_held_ball.by_team == BLUE
    assert w.msg.next_command == Ref.DIRECT_FREE_YELLOW
    # the spot moved >= 1 m from the defense area, nearest to the ball
    assert w.teleports[-1][0] == pytest.approx(BLUE_AREA_FRONT + 1.0, abs=1e-3)
    assert w.teleports[-1][1] == pytest.approx(0.5)


def test_boundary_crossing_after_the_ball_left_the_field():
    w = playing_world()
    w.place_ball(2.0, 4.3, 0.5)
    w.kick(YELLOW, 2, (0.0, 3.0, 2.0), TouchKind.CHIP)
    w.run(0.3)  # over the touch line, then over the wall
    kinds = w.event_types()
    assert GameEvent.BALL_LEFT_FIELD_TOUCH_LINE in kinds
    assert GameEvent.BOUNDARY_CROSSING in kinds
    assert w.msg.yellow.foul_counter == 1
    assert w.teleports  # a ball beyond the wall is placed by the referee
    assert w.msg.next_command == Ref.DIRECT_FREE_BLUE


def test_interfering_with_the_placement_adds_time():
    w = playing_world()
    w.place_ball(2.0, 4.3)
    w.kick(YELLOW, 2, (0.0, 2.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    w.ball_vel[:] = 0.0
    w.until_command(Ref.BALL_PLACEMENT_BLUE, 5.0)
    w.bot(YELLOW, 2).pos[:] = (2.3, 4.4)  # next to the ball-to-target segment
    w.run(2.2)
    evs = w.events_of(GameEvent.BOT_INTERFERED_PLACEMENT)
    assert len(evs) == 1 and evs[0].bot_interfered_placement.by_team == YELLOW
    assert w.msg.current_action_time_remaining == pytest.approx(
        (30.0 + 10.0 - 2.2) * 1e6, abs=3 * DT * 1e6
    )
    assert w.msg.yellow.foul_counter == 1


def test_fouls_off_raises_nothing():
    w = standard_world(fouls=False, prepare_time_s=4.0)
    w.bot(BLUE, 2).vel[:] = (3.0, 0.0)
    w.bot(YELLOW, 1).pos[:] = (0.2, 0.0)
    w.until_command(Ref.PREPARE_KICKOFF_YELLOW, 8.0)
    assert w.events == []


def test_second_attacker_too_close_in_one_stoppage_halts():
    w = standard_world(prepare_time_s=7.0)
    w.bot(YELLOW, 1).pos[:] = (BLUE_AREA_FRONT + RAD + 0.1, 1.0)
    w.bot(YELLOW, 2).pos[:] = (BLUE_AREA_FRONT + RAD + 0.1, -1.0)
    w.until_command(Ref.STOP)
    w.until_command(Ref.HALT, 5.0)
    evs = w.events_of(GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA)
    assert [e.attacker_too_close_to_defense_area.by_bot for e in evs] == [1, 2]
    assert w.msg.next_command == Ref.PREPARE_KICKOFF_YELLOW  # a pending kick-off stays
    w.until_command(Ref.STOP, 2.0)
    w.until_command(Ref.PREPARE_KICKOFF_YELLOW, 10.0)
    assert len(w.events_of(GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA)) == 2


def test_attacker_too_close_in_stop_gives_the_pending_free_kick_away():
    w = playing_world(placement="auto", prepare_time_s=4.0)
    w.place_ball(2.0, 4.3)
    w.kick(YELLOW, 2, (0.0, 2.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    assert w.msg.next_command == Ref.DIRECT_FREE_BLUE
    w.bot(BLUE, 2).pos[:] = (-(BLUE_AREA_FRONT + RAD + 0.1), 1.0)  # near yellow's area
    w.run(2.1)
    assert w.events[-1].type == GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA
    assert w.msg.next_command == Ref.DIRECT_FREE_YELLOW
    w.bot(BLUE, 2).pos[:] = (0.0, -3.0)
    w.until_command(Ref.DIRECT_FREE_YELLOW, 5.0)


def test_ball_in_the_defense_area_for_less_than_5_s_is_no_foul():
    w = playing_world()
    w.place_ball(-4.6, 0.5)
    w.run(4.5)
    w.ball_vel[:] = (2.0, 0.0, 0.0)  # the keeper clears it
    w.run(1.5)
    assert not w.events_of(GameEvent.KEEPER_HELD_BALL)
    assert w.command == Ref.NORMAL_START


@pytest.mark.parametrize(("pos", "fires"), [((2.3, 4.4), True), ((3.2, 4.4), False)])
def test_placement_interference_only_near_the_ball_path(pos, fires):
    w = playing_world()
    w.place_ball(2.0, 4.3)
    w.kick(YELLOW, 2, (0.0, 2.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    w.ball_vel[:] = 0.0
    w.until_command(Ref.BALL_PLACEMENT_BLUE, 5.0)
    w.bot(YELLOW, 2).pos[:] = pos
    w.run(2.2)
    evs = w.events_of(GameEvent.BOT_INTERFERED_PLACEMENT)
    assert len(evs) == (1 if fires else 0)
    assert GameEvent.BOUNDARY_CROSSING not in w.event_types()  # the ball stayed inside the wall


def test_no_double_touch_after_a_free_kick_that_timed_out_untouched():
    w = free_kick_world()
    w.run(5.2)  # in play by timeout, nobody touched
    assert w.ref.state.ball_in_play
    for _ in range(2):
        w.step(touches=[w.touch(BLUE, 2)])
        w.run(0.2)
    assert GameEvent.ATTACKER_DOUBLE_TOUCHED_BALL not in w.event_types()


def test_a_referee_teleport_in_stop_restarts_the_grace_for_the_new_spot():
    # The referee puts the ball back on its spot late in STOP, next to a robot: the robot gets
    # STOP's grace from then on to clear it, as from the start of STOP.
    w = playing_world(placement="auto", prepare_time_s=8.0)
    spot = (2.0, A.half_width - 0.2)
    w.place_ball(*spot)
    w.kick(YELLOW, 2, (0.0, 2.0, 0.0))
    w.run_until(lambda u: u.message.command == Ref.STOP, 2.0)
    w.run(0.1)
    assert w.teleports and w.teleports[-1] == pytest.approx(spot)
    w.run(1.5)
    w.place_ball(spot[0] + 0.8, spot[1])  # knocked off the spot
    w.bot(BLUE, 2).pos[:] = (spot[0] - 0.3, spot[1])  # 0.8+ m from the ball, 0.3 m from the spot
    n = len(w.teleports)
    w.run_until(lambda u: u.ball_teleport is not None, 1.0)
    assert len(w.teleports) == n + 1
    t_back = w.t
    w.run(1.9)
    assert not w.events_of(GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT)
    w.run(0.3)
    evs = w.events_of(GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT)
    assert len(evs) == 1 and evs[0].defender_too_close_to_kick_point.by_bot == 2
    assert w.t - t_back >= 2.0
