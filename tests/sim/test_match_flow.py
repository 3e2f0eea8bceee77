"""The simulator and its auto-referee together: goals, ball out, fouls, as a match runs them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.proto import ssl_gc_game_event_pb2 as ge_pb2
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.sim.referee import RefereeConfig
from smallsize.sim.scenario import eventually
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.world.command import RobotCommand

Cmd = referee_pb2.Referee.Command
EventType = ge_pb2.GameEvent.Type
FACE_TO_BALL = 0.08 + 0.0215 + 0.002


def _sim(blue=0, yellow=1, **cfg):
    config = RefereeConfig(
        division="A",
        placement="auto",
        first_kickoff_team=YELLOW,
        blue_team_on_positive_half=False,
        **cfg,
    )
    return Simulator(FieldGeometry.division_a(), blue=blue, yellow=yellow, referee=config)


def _events(outs):
    return [e.type for o in outs for e in o.events]


def _until_command(sim, command, frames, commands=lambda k: None):
    return eventually(
        sim,
        commands,
        lambda o: o.referee.command == command,
        frames,
        what=f"command {Cmd.Name(command)}",
    )


def test_kick_at_an_empty_goal_scores_and_the_other_team_kicks_off():
    sim = _sim()
    # Yellow defends +x (blue is on the negative half) and attacks the goal at -x.
    sim.teleport_robot(YELLOW, 0, (FACE_TO_BALL, 0.0), math.pi)
    _until_command(sim, Cmd.NORMAL_START, 60 * 12)
    shoot = {YELLOW: [RobotCommand(0, kick_speed=5.0)]}
    outs = []
    _, out = eventually(
        sim,
        lambda k: shoot,
        lambda o: outs.append(o) or o.referee.yellow.score,
        60 * 4,
        what="goal counted",
    )
    assert out.referee.yellow.score == 1 and out.referee.blue.score == 0
    assert EventType.GOAL in _events(outs)
    _, out = _until_command(sim, Cmd.PREPARE_KICKOFF_BLUE, 60 * 6)
    for _ in range(3):
        out = sim.step()
    assert np.hypot(*out.truth.ball_pos[:2]) < 0.05  # the ball back on the centre spot


def test_ball_out_over_the_touch_line_gives_the_opponent_a_free_kick_at_the_spot():
    sim = _sim()
    sim.teleport_robot(YELLOW, 0, (FACE_TO_BALL * 0.0 + 0.0, -FACE_TO_BALL), math.pi / 2)
    _until_command(sim, Cmd.NORMAL_START, 60 * 12)
    # Kick across the field: the ball leaves over the touch line at y = +4.5.
    out_events = []
    _, out = _until_command(
        sim,
        Cmd.DIRECT_FREE_BLUE,
        60 * 12,
        lambda k: {YELLOW: [RobotCommand(0, kick_speed=4.0)]},
    )
    for _ in range(2):
        out = sim.step()
        out_events += _events([out])
    ball = out.truth.ball_pos
    assert ball[1] == pytest.approx(4.5 - 0.2, abs=0.03)
    assert abs(ball[0]) < 0.5
    assert out.referee.command == Cmd.DIRECT_FREE_BLUE


def test_robot_at_two_metres_per_second_in_stop_is_reported():
    sim = _sim(blue=1, yellow=0, prepare_time_s=6.0)
    sim.teleport_robot(BLUE, 0, (-4.0, -3.0), 0.0)
    _until_command(sim, Cmd.STOP, 120)
    outs = []
    eventually(
        sim,
        lambda k: {BLUE: [RobotCommand(0, forward=2.0)]},
        lambda o: outs.append(o) or EventType.BOT_TOO_FAST_IN_STOP in _events([o]),
        60 * 4,
        what="too fast in STOP",
    )
    fouls = [e for o in outs for e in o.events if e.type == EventType.BOT_TOO_FAST_IN_STOP]
    assert fouls[0].bot_too_fast_in_stop.by_team == BLUE
    assert fouls[0].bot_too_fast_in_stop.speed > 1.5


def test_robot_at_one_metre_per_second_in_stop_is_not_reported():
    sim = _sim(blue=1, yellow=0, prepare_time_s=6.0)
    sim.teleport_robot(BLUE, 0, (-4.0, -3.0), 0.0)
    _until_command(sim, Cmd.STOP, 120)
    events = []
    for _ in range(60 * 4):
        events += _events([sim.step({BLUE: [RobotCommand(0, forward=1.0)]})])
    assert EventType.BOT_TOO_FAST_IN_STOP not in events
