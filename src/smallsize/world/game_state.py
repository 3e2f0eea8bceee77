"""The referee's game state, from our side: what the current command obliges our robots to do.

`GameStateTracker.update(referee, ball, t)` turns each `Referee` message (or None while no
referee is heard) into a frozen `GameState` in the team-normalized frame (our goal at -x).
It follows ../shared/reference/ssl-rules.md §3:

- HALT: nothing moves. STOP: < 1.5 m/s, 0.5 m from the ball, 0.2 m from their defense area.
- PREPARE_KICKOFF_X / PREPARE_PENALTY_X: positions for the restart; X's kicker may approach.
- NORMAL_START after a prepare: X's kicker may play; the ball is in play once it moved 0.05 m
  (or 10 s passed). DIRECT_FREE_X likewise (5 s in Division A, 10 s in B). The time is the
  referee's `current_action_time_remaining` (in play below zero) where the message has it, as
  the rules reset it when a defender comes too close; else counted from the command. At their
  restart we count it in play only after 0.15 m (BALL_MOVED_THEIR_RESTART).
  INDIRECT_FREE_X is treated as DIRECT_FREE_X (deprecated).
- FORCE_START: the ball is in play at once. BALL_PLACEMENT_X: X places the ball at the
  designated position; the other team keeps 0.5 m from the ball-target stadium.
- TIMEOUT_X: anything goes, we stand. An unknown command is treated as STOP and logged.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from enum import Enum

import numpy as np
from google.protobuf import unknown_fields

from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2

log = logging.getLogger(__name__)

Command = referee_pb2.Referee.Command
YELLOW, BLUE = 1, 2
STOP_SPEED_LIMIT = 1.5  # m/s, rules
BALL_MOVED_IN_PLAY = 0.05  # m, rules: the ball is in play once it moved this far
# At their restart we wait for more: going for the ball early is a foul (too close to the kick
# point), while their kick carries the ball past this within a frame or two; vision noise or
# their kicker nudging the ball while lining up does not.
BALL_MOVED_THEIR_RESTART = 0.15  # m
KICKOFF_IN_PLAY_AFTER = 10.0  # s


class Phase(Enum):
    HALT = "halt"
    STOP = "stop"
    RUNNING = "running"  # normal play: both teams may play the ball
    KICKOFF_PREPARE = "kickoff_prepare"
    KICKOFF = "kickoff"  # after NORMAL_START, until the ball is in play
    PENALTY_PREPARE = "penalty_prepare"
    PENALTY = "penalty"
    FREE_KICK = "free_kick"
    BALL_PLACEMENT = "ball_placement"
    TIMEOUT = "timeout"


# Commands that name a team, and what they start.
_TEAM_COMMANDS = {
    Command.PREPARE_KICKOFF_YELLOW: (Phase.KICKOFF_PREPARE, YELLOW),
    Command.PREPARE_KICKOFF_BLUE: (Phase.KICKOFF_PREPARE, BLUE),
    Command.PREPARE_PENALTY_YELLOW: (Phase.PENALTY_PREPARE, YELLOW),
    Command.PREPARE_PENALTY_BLUE: (Phase.PENALTY_PREPARE, BLUE),
    Command.DIRECT_FREE_YELLOW: (Phase.FREE_KICK, YELLOW),
    Command.DIRECT_FREE_BLUE: (Phase.FREE_KICK, BLUE),
    Command.INDIRECT_FREE_YELLOW: (Phase.FREE_KICK, YELLOW),
    Command.INDIRECT_FREE_BLUE: (Phase.FREE_KICK, BLUE),
    Command.TIMEOUT_YELLOW: (Phase.TIMEOUT, YELLOW),
    Command.TIMEOUT_BLUE: (Phase.TIMEOUT, BLUE),
    Command.BALL_PLACEMENT_YELLOW: (Phase.BALL_PLACEMENT, YELLOW),
    Command.BALL_PLACEMENT_BLUE: (Phase.BALL_PLACEMENT, BLUE),
    # Deprecated goal commands: the score is in TeamInfo; behave as in STOP.
    Command.GOAL_YELLOW: (Phase.STOP, None),
    Command.GOAL_BLUE: (Phase.STOP, None),
}


@dataclass(frozen=True)
class GameState:
    """What the referee currently asks, seen from our team. Positions team-normalized (m)."""

    phase: Phase
    # True: the restart (kickoff, free kick, penalty, placement, timeout) is ours; False: theirs;
    # None: neutral (halt, stop, running).
    ours: bool | None
    command: int  # the raw Referee.Command (after unknown -> STOP)
    command_counter: int
    stage: int
    ball_in_play: bool
    placement_target: np.ndarray | None  # where the ball must be placed, or None
    next_phase: Phase | None  # the restart that follows the current STOP/placement
    next_ours: bool | None
    our_goalie: int | None
    their_goalie: int | None
    our_score: int = 0
    their_score: int = 0
    our_max_robots: int | None = None
    we_can_place_ball: bool = True
    # Which side we defend in the vision frame (None until the referee says).
    we_defend_positive_x: bool | None = None
    action_time_remaining: float | None = None  # s
    since_command: float = 0.0  # s since the current command began

    @property
    def speed_limit(self) -> float | None:
        """The rules' speed limit now (m/s), None when there is none (only STOP has one: the
        kick-off and penalty preparations that follow it do not)."""
        if self.phase is Phase.STOP:
            return STOP_SPEED_LIMIT
        if self.phase is Phase.HALT:
            return 0.0
        return None

    @property
    def stopped(self) -> bool:
        """Play is stopped for both teams (STOP or a prepare/placement of either team)."""
        return self.phase in (
            Phase.STOP,
            Phase.KICKOFF_PREPARE,
            Phase.PENALTY_PREPARE,
            Phase.BALL_PLACEMENT,
        )

    def is_(self, phase: Phase, ours: bool | None = None) -> bool:
        return self.phase is phase and (ours is None or self.ours == ours)


NO_REFEREE = GameState(Phase.HALT, None, Command.HALT, 0, 0, False, None, None, None, None, None)


def _unknown_command(msg: referee_pb2.Referee) -> bool:
    """True when the message carried a command number this protocol version does not know."""
    try:
        return any(f.field_number == 4 for f in unknown_fields.UnknownFieldSet(msg))
    except Exception:  # noqa: BLE001 - a runtime without the API: assume known
        return False


class GameStateTracker:
    """Follows the referee messages; remembers where the ball was when a restart began."""

    def __init__(self, our_color: int, division: str = "A") -> None:
        if our_color not in (YELLOW, BLUE):
            raise ValueError("our_color must be YELLOW (1) or BLUE (2)")
        self.our_color = our_color
        self.free_kick_in_play_after = 5.0 if division == "A" else 10.0
        self._counter: int | None = None
        self._command_t = 0.0
        self._ball_at_command: np.ndarray | None = None
        self._in_play = False
        self._restart: tuple[Phase, bool | None] | None = None
        self.unknown_commands = 0
        self.state = NO_REFEREE

    def _side(self, team: int | None) -> bool | None:
        return None if team is None else team == self.our_color

    def update(
        self, referee: referee_pb2.Referee | None, ball: np.ndarray | None, t: float
    ) -> GameState:
        if referee is None:
            return self.state
        command = referee.command
        if _unknown_command(referee):
            self.unknown_commands += 1
            log.warning("unknown referee command; treating it as STOP")
            command = Command.STOP
        if referee.command_counter != self._counter:
            self._new_command(command, ball, t)
            self._counter = referee.command_counter
        phase, ours = self._phase_of(command)
        ball_xy = None if ball is None else np.asarray(ball, float)[:2]
        remaining = (
            referee.current_action_time_remaining / 1e6
            if referee.HasField("current_action_time_remaining")
            else None
        )
        in_play = self._ball_in_play(phase, ball_xy, t, ours, remaining)
        if phase in (Phase.KICKOFF, Phase.FREE_KICK, Phase.PENALTY) and in_play:
            phase, ours = Phase.RUNNING, None
        we_positive = None
        if referee.HasField("blue_team_on_positive_half"):
            we_positive = referee.blue_team_on_positive_half == (self.our_color == BLUE)
        flip = -1.0 if we_positive else 1.0
        target = None
        if phase is Phase.BALL_PLACEMENT and referee.HasField("designated_position"):
            p = referee.designated_position
            target = np.array([p.x, p.y]) / 1000.0 * flip
        next_phase = next_ours = None
        if referee.HasField("next_command"):
            next_phase, next_ours = self._phase_of(referee.next_command, upcoming=True)
        us, them = (
            (referee.yellow, referee.blue)
            if self.our_color == YELLOW
            else (referee.blue, referee.yellow)
        )
        self.state = GameState(
            phase=phase,
            ours=ours,
            command=int(command),
            command_counter=referee.command_counter,
            stage=int(referee.stage),
            ball_in_play=phase is Phase.RUNNING,
            placement_target=target,
            next_phase=next_phase,
            next_ours=next_ours,
            our_goalie=us.goalkeeper,
            their_goalie=them.goalkeeper,
            our_score=us.score,
            their_score=them.score,
            our_max_robots=us.max_allowed_bots if us.HasField("max_allowed_bots") else None,
            we_can_place_ball=us.can_place_ball if us.HasField("can_place_ball") else True,
            we_defend_positive_x=we_positive,
            action_time_remaining=(
                referee.current_action_time_remaining / 1e6
                if referee.HasField("current_action_time_remaining")
                else None
            ),
            since_command=t - self._command_t,
        )
        return self.state

    def _new_command(self, command: int, ball, t: float) -> None:
        self._command_t = t
        self._ball_at_command = None if ball is None else np.asarray(ball, float)[:2].copy()
        self._in_play = command == Command.FORCE_START
        if command in _TEAM_COMMANDS:
            phase, team = _TEAM_COMMANDS[command]
            if phase in (Phase.KICKOFF_PREPARE, Phase.PENALTY_PREPARE):
                self._restart = (phase, self._side(team))
        elif command == Command.NORMAL_START:
            pass  # continues the prepared restart
        elif command not in (Command.HALT,):
            self._restart = None

    def _phase_of(self, command: int, upcoming: bool = False) -> tuple[Phase, bool | None]:
        if command == Command.HALT:
            return Phase.HALT, None
        if command == Command.STOP:
            return Phase.STOP, None
        if command == Command.FORCE_START:
            return Phase.RUNNING, None
        if command == Command.NORMAL_START:
            if upcoming or self._restart is None:
                return Phase.RUNNING, None
            prepared, ours = self._restart
            return (Phase.KICKOFF if prepared is Phase.KICKOFF_PREPARE else Phase.PENALTY), ours
        if command in _TEAM_COMMANDS:
            phase, team = _TEAM_COMMANDS[command]
            return phase, self._side(team)
        return Phase.STOP, None

    def _ball_in_play(
        self,
        phase: Phase,
        ball: np.ndarray | None,
        t: float,
        ours: bool | None,
        remaining: float | None = None,
    ) -> bool:
        if phase is Phase.RUNNING:
            return True
        if phase not in (Phase.KICKOFF, Phase.FREE_KICK, Phase.PENALTY):
            return False
        if self._in_play:
            return True
        if ball is not None:
            if self._ball_at_command is None:
                self._ball_at_command = ball.copy()
            else:
                moved = BALL_MOVED_THEIR_RESTART if ours is False else BALL_MOVED_IN_PLAY
                if np.hypot(*(ball - self._ball_at_command)) >= moved:
                    self._in_play = True
        if phase is not Phase.PENALTY:
            if remaining is not None:
                # The referee's own clock: below zero the restart is running. It restarts
                # when a defender comes too close (the rules reset the kicker's time), which a
                # count from the command cannot know: we went for their ball 3 s early.
                if remaining < 0.0:
                    self._in_play = True
            else:
                limit = (
                    self.free_kick_in_play_after
                    if phase is Phase.FREE_KICK
                    else KICKOFF_IN_PLAY_AFTER
                )
                if t - self._command_t >= limit:
                    self._in_play = True
        return self._in_play
