"""The whole team (perception -> navigation) in the simulator obeys the referee's commands.

smallsize plays blue against the scripted `wall` opponent, Division B, realistic vision; the
conditions are checked on the simulator's ground truth and on the commands the team sends.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.proto import ssl_gc_game_event_pb2 as ge_pb2
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.sim.match import match_latencies
from smallsize.sim.opponents import make_opponent
from smallsize.sim.referee import RefereeConfig, _Touch
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.team import Team

Cmd = referee_pb2.Referee.Command
ROBOT_R = 0.09


class Match:
    """Simulator + our team (blue) + the wall opponent (yellow), one frame per `step()`."""

    def __init__(self, seed: int = 3, first_kickoff: int = YELLOW, **referee):
        field = FieldGeometry.division_b()
        cfg = RefereeConfig(
            division="B",
            half_duration_s=120.0,
            yellow_can_place_ball=False,
            first_kickoff_team=first_kickoff,
            **referee,
        )
        self.sim = Simulator(field, blue=6, yellow=6, seed=seed, realism="realistic", referee=cfg)
        latency, delay = match_latencies(self.sim)  # as `smallsize match` sets the teams up
        self.team = Team(BLUE, field, config=latency, seed=seed)
        self.opponent = make_opponent("wall", YELLOW, field, seed=seed + 1, perception_delay=delay)
        self.commands: dict = {}
        self.out = None
        self.ours = None

    def step(self):
        self.out = self.sim.step(self.commands)
        self.ours = self.team.step(self.out.vision, self.out.referee)
        self.commands = {
            BLUE: self.ours.commands,
            YELLOW: self.opponent.step(self.out.truth, self.out.referee),
        }
        return self.out

    def until(self, cond, seconds: float, what: str):
        for _ in range(int(seconds * 60)):
            out = self.step()
            if cond(out):
                return out
        pytest.fail(f"{what} not reached within {seconds} s")

    def blue_rows(self):
        truth = self.out.truth
        return np.flatnonzero((truth.robot_team == BLUE) & truth.robot_present)


def test_halt_is_answered_at_once_and_stop_is_obeyed():
    m = Match()
    # The match begins in HALT: every command is zero from the first frame on.
    m.step()
    assert m.out.referee.command == Cmd.HALT
    assert all(c.forward == c.left == c.angular == c.kick_speed == 0 for c in m.ours.commands)
    m.until(lambda o: o.referee.command == Cmd.STOP, 5, "STOP")
    stop_start = m.out.t
    while m.out.referee.command == Cmd.STOP:
        m.step()
        truth = m.out.truth
        if truth.t - stop_start < 2.0:  # the rules' grace to slow down and clear the ball
            continue
        rows = m.blue_rows()
        speeds = np.hypot(*truth.robot_vel[rows].T)
        assert speeds.max() <= 1.5, f"too fast in STOP at t={truth.t:.2f}: {speeds.max():.2f}"
        gaps = np.hypot(*(truth.robot_pos[rows] - truth.ball_pos[:2]).T) - ROBOT_R
        assert gaps.min() >= 0.5, f"too close to the ball in STOP: {gaps.min():.2f} m"


def test_their_kickoff_keeps_us_in_our_half_and_out_of_the_circle():
    m = Match(first_kickoff=YELLOW)
    m.until(lambda o: o.referee.command == Cmd.PREPARE_KICKOFF_YELLOW, 10, "their kickoff")
    prepared = m.out.t
    sign = -1.0  # blue defends -x in the first half (blue_team_on_positive_half is False)
    while m.out.referee.command in (Cmd.PREPARE_KICKOFF_YELLOW, Cmd.NORMAL_START):
        m.step()
        truth = m.out.truth
        if truth.t - prepared < 2.5 or np.hypot(*truth.ball_pos[:2]) > 0.05:
            if np.hypot(*truth.ball_pos[:2]) > 0.05:
                break  # the ball is in play: the restrictions end
            continue
        rows = m.blue_rows()
        pos = truth.robot_pos[rows]
        assert (pos[:, 0] * sign >= -0.01).all(), "a robot left our half at their kickoff"
        assert (np.hypot(*pos.T) >= 0.5 + ROBOT_R - 0.02).all(), "a robot in the centre circle"
        if truth.t - prepared > 12:
            break


def test_our_ball_placement_succeeds():
    m = Match(first_kickoff=BLUE, placement="team")
    m.until(lambda o: o.referee.command == Cmd.NORMAL_START, 15, "kickoff")
    # Yellow touched the ball last and it left over the touch line: our free kick, we place.
    m.sim.teleport_ball((1.0, 3.05, 0.0215), (0.0, 0.3, 0.0))
    ref = m.sim.referee
    ref._last_touch = _Touch(YELLOW, 1, m.out.t, (1.0, 3.0), False)  # noqa: SLF001
    events = []

    def placed(o):
        events.extend(o.events)
        return any(e.type == ge_pb2.GameEvent.PLACEMENT_SUCCEEDED for e in o.events) or any(
            e.type == ge_pb2.GameEvent.PLACEMENT_FAILED for e in o.events
        )

    m.until(placed, 50, "the end of a placement")
    kinds = [e.type for e in events]
    if ge_pb2.GameEvent.PLACEMENT_FAILED in kinds:
        failed = next(e for e in events if e.type == ge_pb2.GameEvent.PLACEMENT_FAILED)
        pytest.fail(f"ball placement failed: {failed.placement_failed}")
    assert ge_pb2.GameEvent.PLACEMENT_SUCCEEDED in kinds
    assert math.isfinite(m.out.truth.ball_pos[0])


def test_their_free_kick_keeps_us_half_a_metre_from_the_ball():
    m = Match(first_kickoff=BLUE)
    m.until(lambda o: o.referee.command == Cmd.NORMAL_START, 15, "kickoff")
    # We touched the ball last and it left over the touch line: their free kick.
    m.sim.teleport_ball((-1.0, -3.05, 0.0215), (0.0, -0.3, 0.0))
    m.sim.referee._last_touch = _Touch(BLUE, 2, m.out.t, (-1.0, -3.0), False)  # noqa: SLF001
    out = m.until(lambda o: o.referee.command == Cmd.DIRECT_FREE_YELLOW, 20, "their free kick")
    fouls = []
    ball0 = out.truth.ball_pos[:2].copy()
    for _ in range(60 * 4):
        out = m.step()
        fouls += [
            e for e in out.events if e.type == ge_pb2.GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT
        ]
        if out.referee.command != Cmd.DIRECT_FREE_YELLOW:
            break
        if np.hypot(*(out.truth.ball_pos[:2] - ball0)) > 0.05:
            break  # kicked: in play
        rows = m.blue_rows()
        gaps = np.hypot(*(out.truth.robot_pos[rows] - out.truth.ball_pos[:2]).T) - ROBOT_R
        assert gaps.min() >= 0.5, f"a robot {gaps.min():.2f} m from the ball at their free kick"
    assert not [f for f in fouls if f.defender_too_close_to_kick_point.by_team == BLUE]
