"""A full match for scenario tests: the simulator, our team (blue) and the `wall` opponent.

    m = Match(first_kickoff=BLUE)
    m.until(lambda o: o.referee.command == Cmd.NORMAL_START, 10, "kickoff")
    m.run(2.0)                                # 2 s more, recorded in m.frames
    m.frames[-1].events                       # what the auto-referee raised in the last frame

Division B, realistic vision; conditions are checked on the simulator's ground truth, on the
commands our team sends and on the auto-referee's game events. Situations are made the way a
match makes them: the ball teleported over a line (`ball_out`), a defender touching the ball in
its own defense area (`provoke_penalty`), or a referee command both teams hear in place of the
auto-referee's (`override`: a HALT in the middle of play, TIMEOUT_X, which the auto-referee does
not send). The teams only ever see vision packets and referee messages.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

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
GameEvent = ge_pb2.GameEvent
ROBOT_R = 0.09  # m, robot radius: the rules measure distances from the robot's edge
FIELD = FieldGeometry.division_b()
BALL_R = FIELD.ball_radius
# A counter offset for overridden commands, so the teams see each override (and its end) as
# a new command, whatever the auto-referee's own counter does meanwhile.
_OVERRIDE_COUNTER = 100_000
# Short referee times for the opening kick-off of a test that only needs the game running.
_QUICK = {"halt_time_s": 0.1, "prepare_time_s": 0.3, "kickoff_prepare_s": 0.3}


@dataclass(frozen=True)
class Frame:
    """What one frame of a match showed (vision frame coordinates, SI units)."""

    t: float
    command: int  # the auto-referee's command
    seen: int  # the command the teams heard (differs only under `Match.override`)
    ball_in_play: bool  # the auto-referee's judgement
    ball: np.ndarray  # (3,) ball centre
    ids: np.ndarray  # (k,) our (blue) robot ids on the field
    pos: np.ndarray  # (k, 2) their centres
    vel: np.ndarray  # (k, 2)
    touches: tuple  # BallTouch of this frame (both teams)
    commands: tuple  # the RobotCommands our team sent this frame
    events: tuple  # game events raised this frame

    def robot(self, robot_id: int) -> int:
        """Row of our robot `robot_id`."""
        return int(np.flatnonzero(self.ids == robot_id)[0])


class Match:
    """Simulator + our team (blue) + the wall opponent (yellow), one vision frame per `step()`.

    In the first half blue defends the goal at -x (its goal is at -4.5 m, their goal at +4.5 m),
    the same sides as our team-normalized frame.
    quick: the opening HALT, STOP and kick-off prepare are cut short; the referee's standard
    times apply from the first NORMAL_START on.
    """

    def __init__(self, seed: int = 3, first_kickoff: int = YELLOW, quick: bool = False, **referee):
        referee.setdefault("yellow_can_place_ball", False)  # the wall opponent cannot place
        self.config = RefereeConfig(
            division="B", half_duration_s=120.0, first_kickoff_team=first_kickoff, **referee
        )
        start = dataclasses.replace(self.config, **_QUICK) if quick else self.config
        self.sim = Simulator(FIELD, blue=6, yellow=6, seed=seed, realism="realistic", referee=start)
        self._quick = quick
        latency, delay = match_latencies(self.sim)  # as `smallsize match` sets the teams up
        self.team = Team(BLUE, FIELD, config=latency, seed=seed)
        self.opponent = make_opponent("wall", YELLOW, FIELD, seed=seed + 1, perception_delay=delay)
        self.commands: dict = {}
        self.out = None
        self.ours = None
        self.frames: list[Frame] = []  # every frame of the match so far
        self.seen: referee_pb2.Referee | None = None  # the referee message the teams got
        self._override: tuple[int, int] | None = None

    # --- stepping ---------------------------------------------------------------------------
    def step(self):
        self.out = self.sim.step(self.commands)
        if self._quick and self.out.referee.command == Cmd.NORMAL_START:
            self.sim.referee.config = self.config  # the opening kick-off is done
            self._quick = False
        msg = self.out.referee
        if self._override is not None:
            msg = referee_pb2.Referee()
            msg.CopyFrom(self.out.referee)
            msg.command, msg.command_counter = self._override
            msg.ClearField("next_command")
            msg.ClearField("designated_position")
            msg.ClearField("current_action_time_remaining")
        self.seen = msg
        self.ours = self.team.step(self.out.vision, msg)
        self.commands = {
            BLUE: self.ours.commands,
            YELLOW: self.opponent.step(self.out.truth, msg),
        }
        truth = self.out.truth
        rows = self.blue_rows()
        self.frames.append(
            Frame(
                t=self.out.t,
                command=self.out.referee.command,
                seen=msg.command,
                ball_in_play=self.sim.referee.state.ball_in_play,
                ball=truth.ball_pos.copy(),
                ids=truth.robot_id[rows].copy(),
                pos=truth.robot_pos[rows].copy(),
                vel=truth.robot_vel[rows].copy(),
                touches=tuple(truth.touches),
                commands=tuple(self.ours.commands),
                events=tuple(self.out.events),
            )
        )
        return self.out

    def until(self, cond, seconds: float, what: str):
        """Step until cond(out) holds (`eventually`); fail after `seconds`."""
        for _ in range(round(seconds * 60)):
            out = self.step()
            if cond(out):
                return out
        pytest.fail(f"{what} not reached within {seconds} s (t = {self.out.t:.2f} s)")

    def run(self, seconds: float):
        """Step `seconds` (the frames are recorded in `frames`, for `always` checks)."""
        for _ in range(round(seconds * 60)):
            self.step()
        return self.out

    def until_command(self, command: int, seconds: float):
        return self.until(lambda o: o.referee.command == command, seconds, Cmd.Name(command))

    # --- situations -------------------------------------------------------------------------
    def start_play(self, ball=(0.6, 0.8)):
        """Past the opening kick-off: NORMAL_START, then the ball moved, so it is in play."""
        self.until_command(Cmd.NORMAL_START, 12)
        self.sim.teleport_ball((*ball, BALL_R))
        self.step()

    def ball_out(self, pos, vel, last_touch: int, robot_id: int = 2):
        """The ball rolls over a line at pos; `last_touch`'s robot touched it last."""
        self.sim.teleport_ball((pos[0], pos[1], BALL_R), (vel[0], vel[1], 0.0))
        touch = _Touch(last_touch, robot_id, self.out.t, (pos[0], pos[1]), False)
        self.sim.referee._last_touch = touch  # noqa: SLF001 - as the physics would record it

    def provoke_penalty(self, defender_team: int, robot_id: int = 3):
        """A non-keeper of `defender_team`, entirely inside its own defense area, gets the ball."""
        sign = -1.0 if defender_team == BLUE else 1.0  # blue defends -x in the first half
        x = sign * (FIELD.half_length - 0.35)
        self.sim.teleport_robot(defender_team, robot_id, (x, 0.6), 0.0 if sign < 0 else np.pi)
        self.sim.teleport_ball((x - sign * 0.13, 0.6, BALL_R), (sign * 1.0, 0.0, 0.0))

    def override(self, command: int | None):
        """Both teams hear `command` instead of the auto-referee's (None: the referee again)."""
        if command is None:
            self._override = None
        else:
            self._override = (command, self.out.referee.command_counter + _OVERRIDE_COUNTER)

    # --- reading ----------------------------------------------------------------------------
    def blue_rows(self):
        truth = self.out.truth
        return np.flatnonzero((truth.robot_team == BLUE) & truth.robot_present)
