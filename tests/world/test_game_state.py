import numpy as np
import pytest

from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.world.game_state import BLUE, YELLOW, GameStateTracker, Phase

Cmd = referee_pb2.Referee.Command


def ref(
    command,
    counter,
    *,
    blue_positive=True,
    placement=None,
    next_command=None,
    goalie_yellow=1,
    goalie_blue=2,
):
    msg = referee_pb2.Referee(
        packet_timestamp=0,
        stage=1,
        command=command,
        command_counter=counter,
        command_timestamp=0,
        blue_team_on_positive_half=blue_positive,
    )
    for info, keeper in ((msg.yellow, goalie_yellow), (msg.blue, goalie_blue)):
        info.name, info.score, info.red_cards, info.yellow_cards = "t", 0, 0, 0
        info.timeouts, info.timeout_time, info.goalkeeper = 4, 300_000_000, keeper
    if placement is not None:
        msg.designated_position.x, msg.designated_position.y = placement
    if next_command is not None:
        msg.next_command = next_command
    return msg


def test_kickoff_flow_and_ball_in_play_after_it_moves():
    g = GameStateTracker(BLUE)
    ball = np.zeros(2)
    assert g.update(ref(Cmd.HALT, 0), ball, 0.0).phase is Phase.HALT
    s = g.update(ref(Cmd.PREPARE_KICKOFF_BLUE, 1), ball, 1.0)
    assert s.is_(Phase.KICKOFF_PREPARE, ours=True) and s.speed_limit is None  # only STOP has one
    s = g.update(ref(Cmd.NORMAL_START, 2), ball, 2.0)
    assert s.is_(Phase.KICKOFF, ours=True) and not s.ball_in_play
    s = g.update(ref(Cmd.NORMAL_START, 2), np.array([0.04, 0.0]), 2.1)
    assert s.phase is Phase.KICKOFF
    s = g.update(ref(Cmd.NORMAL_START, 2), np.array([0.06, 0.0]), 2.2)
    assert s.phase is Phase.RUNNING and s.ball_in_play


def test_their_free_kick_becomes_running_after_the_time_limit():
    g = GameStateTracker(YELLOW, division="A")
    s = g.update(ref(Cmd.DIRECT_FREE_BLUE, 1), np.zeros(2), 0.0)
    assert s.is_(Phase.FREE_KICK, ours=False)
    assert g.update(ref(Cmd.DIRECT_FREE_BLUE, 1), np.zeros(2), 4.9).phase is Phase.FREE_KICK
    assert g.update(ref(Cmd.DIRECT_FREE_BLUE, 1), np.zeros(2), 5.1).phase is Phase.RUNNING


def test_their_free_kick_runs_when_the_referees_time_is_up_not_ours():
    # A defender too close resets the kicker's time (rules): the referee's
    # current_action_time_remaining says so; 10 s counted from the command do not.
    g = GameStateTracker(YELLOW, division="B")

    def at(t, remaining):
        msg = ref(Cmd.DIRECT_FREE_BLUE, 1)
        msg.current_action_time_remaining = int(remaining * 1e6)
        return g.update(msg, np.zeros(2), t)

    assert at(0.0, 10.0).is_(Phase.FREE_KICK, ours=False)
    assert at(3.0, 7.0).phase is Phase.FREE_KICK
    assert at(3.1, 10.0).phase is Phase.FREE_KICK  # reset at 3.1 s
    assert at(10.5, 2.6).phase is Phase.FREE_KICK  # past 10 s from the command, not over
    assert at(13.0, 0.1).phase is Phase.FREE_KICK
    assert at(13.2, -0.1).phase is Phase.RUNNING


def test_their_free_kick_is_in_play_only_once_the_ball_clearly_moved():
    # A nudge or vision noise of a few cm at their free kick must not send us at the ball
    # (too close to the kick point); our own free kick is in play after the rules' 0.05 m.
    theirs = GameStateTracker(YELLOW)
    theirs.update(ref(Cmd.DIRECT_FREE_BLUE, 1), np.zeros(2), 0.0)
    assert theirs.update(ref(Cmd.DIRECT_FREE_BLUE, 1), np.array([0.1, 0.0]), 0.1).phase is (
        Phase.FREE_KICK
    )
    assert theirs.update(ref(Cmd.DIRECT_FREE_BLUE, 1), np.array([0.2, 0.0]), 0.2).phase is (
        Phase.RUNNING
    )
    ours = GameStateTracker(BLUE)
    ours.update(ref(Cmd.DIRECT_FREE_BLUE, 1), np.zeros(2), 0.0)
    assert ours.update(ref(Cmd.DIRECT_FREE_BLUE, 1), np.array([0.06, 0.0]), 0.1).phase is (
        Phase.RUNNING
    )


def test_sides_goalies_and_placement_target_are_team_normalized():
    g = GameStateTracker(BLUE)
    s = g.update(
        ref(
            Cmd.BALL_PLACEMENT_BLUE,
            1,
            blue_positive=True,
            placement=(1000, -500),
            next_command=Cmd.DIRECT_FREE_BLUE,
        ),
        None,
        0.0,
    )
    # Blue defends +x, so the vision frame is mirrored for us.
    assert s.we_defend_positive_x is True
    assert s.placement_target == pytest.approx([-1.0, 0.5])
    assert s.is_(Phase.BALL_PLACEMENT, ours=True)
    assert s.next_phase is Phase.FREE_KICK and s.next_ours is True
    assert (s.our_goalie, s.their_goalie) == (2, 1)
    s = GameStateTracker(YELLOW).update(ref(Cmd.STOP, 1, blue_positive=True), None, 0.0)
    assert s.we_defend_positive_x is False


def test_unknown_command_is_treated_as_stop():
    g = GameStateTracker(BLUE)
    # Sent as FORCE_START, then overridden by a command number no protocol version has.
    msg = ref(Cmd.FORCE_START, 1)
    data = msg.SerializeToString()
    # Re-encode the command field (4) with a number no version of the protocol has.
    bad = referee_pb2.Referee()
    bad.ParseFromString(data + bytes([0x20, 99]))
    assert g.update(bad, None, 0.0).phase is Phase.STOP
    assert g.unknown_commands == 1


def test_deprecated_indirect_free_kick_is_a_direct_one():
    s = GameStateTracker(BLUE).update(ref(Cmd.INDIRECT_FREE_BLUE, 1), np.zeros(2), 0.0)
    assert s.is_(Phase.FREE_KICK, ours=True)
