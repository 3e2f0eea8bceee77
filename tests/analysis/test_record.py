"""Goal classification, passes and fouls from synthetic frames."""

from types import SimpleNamespace

import numpy as np

from smallsize.analysis.record import MatchRecorder, format_summary
from smallsize.proto import ssl_gc_game_event_pb2 as ge_pb2
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.sim.truth import BLUE, YELLOW, BallTouch, TouchKind

Cmd = referee_pb2.Referee.Command


def referee(command, counter=1):
    return referee_pb2.Referee(
        packet_timestamp=0,
        stage=1,
        command=command,
        command_counter=counter,
        command_timestamp=0,
        blue_team_on_positive_half=False,
    )


class Frames:
    """Feeds a recorder one frame at a time. Blue attacks +x here (blue defends -x)."""

    def __init__(self):
        self.rec = MatchRecorder(4.5, 3.0, 1.0)
        self.t = 0.0

    def frame(self, ball=(0, 0), vel=(0, 0), touches=(), command=Cmd.FORCE_START, events=()):
        self.t += 1 / 60
        truth = SimpleNamespace(
            t=self.t,
            ball_pos=np.array([*ball, 0.0215]),
            ball_vel=np.array([*vel, 0.0]),
            touches=tuple(BallTouch(team, rid, kind, self.t) for team, rid, kind in touches),
        )
        self.rec.add(truth, referee(command), events)


def goal_event(team):
    ev = ge_pb2.GameEvent(type=ge_pb2.GameEvent.GOAL)
    ev.goal.by_team = team
    return ev


def test_goal_after_a_flat_pass_in_their_half():
    f = Frames()
    f.frame(ball=(1.0, 0.5), touches=[(BLUE, 1, TouchKind.CONTACT)])
    f.frame(ball=(1.0, 0.5), vel=(0.0, -3.0), touches=[(BLUE, 1, TouchKind.KICK)])  # pass
    f.frame(ball=(1.0, -1.0), touches=[(BLUE, 2, TouchKind.CONTACT)])
    f.frame(ball=(1.0, -1.0), vel=(5.0, 0.5), touches=[(BLUE, 2, TouchKind.KICK)])  # shot
    f.frame(ball=(4.6, 0.0), events=[goal_event(BLUE)])
    s = f.rec.summary()
    assert s["score"]["blue"] == 1
    assert s["goals"][0]["situation"] == "offense shot"
    assert s["goals"][0]["kind"] == "flat pass"
    assert s["passes"]["blue"] == {
        "tried": 1,
        "completed": 1,
        "chip_tried": 0,
        "chip_completed": 0,
        "restart_tried": 0,
        "restart_completed": 0,
    }


def test_chip_pass_from_a_corner_kick():
    f = Frames()
    f.frame(ball=(4.3, 2.8), command=Cmd.DIRECT_FREE_BLUE)
    f.frame(
        ball=(4.3, 2.8),
        vel=(-1.0, -2.0),
        touches=[(BLUE, 3, TouchKind.CHIP)],
        command=Cmd.DIRECT_FREE_BLUE,
    )
    f.frame(ball=(3.5, 0.5), touches=[(BLUE, 4, TouchKind.CONTACT)])
    f.frame(ball=(3.5, 0.5), vel=(4.0, 0.0), touches=[(BLUE, 4, TouchKind.KICK)])
    f.frame(ball=(4.6, 0.3), events=[goal_event(BLUE)])
    s = f.rec.summary()
    goal = s["goals"][0]
    assert (goal["situation"], goal["kind"]) == ("corner kick", "chip pass")
    # The corner's chip is a chip pass and a restart pass, completed; the shot is no pass.
    passes = s["passes"]["blue"]
    assert passes["tried"] == passes["completed"] == 1
    assert passes["chip_tried"] == passes["chip_completed"] == 1
    assert passes["restart_tried"] == passes["restart_completed"] == 1
    assert "chips 1 of 1, at restarts 1 of 1" in format_summary(s)


def test_an_open_play_flat_pass_cut_out_is_neither_chip_nor_restart():
    f = Frames()
    f.frame(ball=(4.3, 2.8), command=Cmd.DIRECT_FREE_BLUE)
    f.frame(
        ball=(4.3, 2.8),
        vel=(0, -1.0),
        touches=[(BLUE, 3, TouchKind.KICK)],
        command=Cmd.DIRECT_FREE_BLUE,
    )
    f.frame(ball=(4.3, 2.0), touches=[(BLUE, 4, TouchKind.CONTACT)])
    f.frame(ball=(4.3, 2.0), vel=(-2.0, 0.0), touches=[(BLUE, 4, TouchKind.KICK)])  # open play
    f.frame(ball=(3.0, 2.0), touches=[(YELLOW, 1, TouchKind.CONTACT)])
    p = f.rec.summary()["passes"]["blue"]
    assert (p["tried"], p["completed"]) == (2, 1)
    assert (p["restart_tried"], p["restart_completed"]) == (1, 1)
    assert (p["chip_tried"], p["chip_completed"]) == (0, 0)


def test_interception_and_direct_shot_and_fouls():
    f = Frames()
    # A yellow pass (yellow attacks -x; this one is not aimed at the goal) that blue intercepts.
    f.frame(ball=(1.0, 0.0), vel=(-1.0, 2.0), touches=[(YELLOW, 1, TouchKind.KICK)])
    f.frame(ball=(0.5, 0.0), touches=[(BLUE, 2, TouchKind.CONTACT)])
    f.frame(ball=(0.5, 0.0), vel=(5.0, 0.0), touches=[(BLUE, 2, TouchKind.KICK)])
    foul = ge_pb2.GameEvent(type=ge_pb2.GameEvent.BOT_TOO_FAST_IN_STOP)
    foul.bot_too_fast_in_stop.by_team = YELLOW
    f.frame(ball=(4.6, 0.0), events=[goal_event(BLUE), foul])
    s = f.rec.summary()
    assert (s["goals"][0]["situation"], s["goals"][0]["kind"]) == ("interception", "flat direct")
    assert s["fouls"]["yellow"] == {"BOT_TOO_FAST_IN_STOP": 1}
    assert s["passes"]["yellow"]["tried"] == 1 and s["passes"]["yellow"]["completed"] == 0
    assert "interception" in format_summary(s)
