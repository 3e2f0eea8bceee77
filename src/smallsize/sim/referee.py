"""The embedded simulator's auto-referee: the game controller's match flow plus an autoref.

`AutoReferee.update(truth)` is called once per vision frame with the simulator's exact state
(`SimTruth`, vision frame, SI units) and returns the full `Referee` message of that frame, the
game events raised in it, and where the simulator must put the ball (kick-offs, penalties and
referee-made placements). It is a pure object: no I/O, no clock (time is `truth.t`), no
randomness except the injected `numpy.random.Generator` (used only to draw the placing team
before a force start, as the GC does).

Rules implemented (ssl-rules digest §2-§5 and the GC behaviour marked [GC] there):

Match flow
- Start: stage NORMAL_FIRST_HALF_PRE, HALT for `halt_time_s`, STOP for `prepare_time_s`, then
  PREPARE_KICKOFF_<first_kickoff_team> (ball teleported to the centre), then NORMAL_START once
  `kickoff_prepare_s` passed and the kick-off is ready (ball at the centre, every robot's centre
  at least one robot radius inside its own half, the GC's check, except the kicking team's robots
  inside the centre circle, which the rules allow), or `max_prepare_wait_s` passed.
  The first NORMAL_START / FORCE_START / DIRECT_FREE of a *_PRE stage moves to its half (GC).
- Ball in play: after a kick-off or free kick, when the ball moved >= 0.05 m from where it lay at
  the command, or when `current_action_time_remaining` runs below zero (10 s kick-off, 5 s Div A /
  10 s Div B free kick); the command stays (the GC treats it as running play). FORCE_START is in
  play at once. A penalty is in play after 0.05 m.
- Match clock: `stage_time_left` (and the yellow-card timers) run only while the command is
  NORMAL_START, FORCE_START or DIRECT_FREE_* (stopped in HALT, STOP, PREPARE_*, BALL_PLACEMENT).
  The half-time break counts down whatever the command. *_PRE stages and POST_GAME report 0.
- End of a half: when the clock reaches 0 during play (or at a restart, except a penalty, which
  is still taken): after the 1st half the stage becomes NORMAL_HALF_TIME for `half_time_s`
  (default 12 s, not the rules' 300 s: a simulated match need not wait, but the teams need the
  time to change sides), with STOP so they can, no fouls judged in the break, the sides swap
  (`blue_team_on_positive_half` flips), placement failures reset, then NORMAL_SECOND_HALF_PRE with
  HALT -> STOP -> kick-off for the team that did not kick off the 1st half. After the 2nd half:
  POST_GAME with HALT. A team with >= 10 goals and a lead > 1 ends the match early (POST_GAME).
- After HALT the referee goes to STOP after `halt_time_s`. With auto_continue=False every
  "continue" step (HALT -> STOP, STOP -> restart, PREPARE -> NORMAL_START, end of the break) waits
  for `proceed()`; stopping the game on events stays automatic.

Goals and ball out (the ball "out" when its centre is beyond a line by the ball radius; where it
crossed is interpolated between frames)
- Goal: the ball crossed a goal line with its centre between the posts (|y| < goal_width/2) and
  below the crossbar (z < goal_height), while the game is on. Credited to the team attacking that
  goal. POSSIBLE_GOAL is raised, then GOAL ("auto approved") if valid, else INVALID_GOAL with the
  reason (the GC HALTs on POSSIBLE_GOAL for a human to decide; here the decision is immediate and
  the game goes straight to STOP). Valid (GC checks, in order): the credited team had no more
  robots on the field than max_allowed_bots; the ball never rose above 0.15 m since that team's
  last touch (the tracked maximum is reset at each of its touches and at each restart; not checked
  for penalties); that team committed no non-stopping foul in the last 2 s. A valid goal: score
  + 1, STOP, then PREPARE_KICKOFF_<conceding team>. An invalid goal restarts as a goal-line ball
  out.
- Touch line: BALL_LEFT_FIELD_TOUCH_LINE (by_team/by_bot = last toucher, location = crossing);
  free kick for the other team 0.2 m inside the touch line at the crossing, >= 0.2 m from the goal
  lines. No toucher known: FORCE_START at that spot.
- Goal line: BALL_LEFT_FIELD_GOAL_LINE. Attackers (or nobody known) touched last: goal kick for
  the defenders, 1.0 m from the goal line and 0.2 m from the touch line on the side it left;
  defenders touched last: corner for the attackers, 0.2 m from both lines.
- Div B only: AIMLESS_KICK (the ball crossed the halfway line after the last touch, then the
  opponent goal line outside the goal, not from the kick-off kick) gives a free kick for the
  opponent where the ball was kicked.
- Every spot is moved to the nearest valid spot (>= 0.2 m from all lines, >= 1 m from both
  defense areas; `placement.nearest_valid_spot`).
- Div A: a team whose placement failures reached 5 loses its ball-out free kicks to the opponent.

Stoppages and placement (ssl-rules §3)
- After a stopping event: STOP. The restart (next_command) is decided with the event. Before a
  free kick or force start, the ball is placed at the spot unless placement may be skipped (ball
  stationary (< `stationary_speed`), < 1 m from the target, in the field, >= 0.7 m from both
  defense areas: the kick is then taken where the ball lies).
- Who places: the free-kick taker; for a force start a team drawn with the Generator; the other
  team if that one may not place; after a failure the other team (if it has not failed in this
  stoppage and may place); else the referee. A team may place when its `can_place_ball` is true
  and it has < 5 failures this half. With placement="auto", and when the ball is beyond the
  field walls, the referee places: `ball_teleport` is set on the first STOP frame where placement
  is needed (and repeated every 0.5 s while the ball is not within tolerance of the target). For
  kick-offs and penalties the referee always places, on the PREPARE_* frame (repeated every 0.5 s
  while the ball is more than 0.05 m from the spot).
- The teleported ball may land on a robot standing at the spot; nothing moves robots away, but
  a teleport in STOP restarts STOP's grace: the robots get `stop_grace_s` to clear the new spot
  before the STOP distance and speed fouls are judged again (a human referee placing the ball
  gives the robots that time too).
- Team placement: after `prepare_time_s` of STOP, BALL_PLACEMENT_<placer> with
  designated_position (mm) and 30 s (+10 s per BOT_INTERFERED_PLACEMENT). Success: ball speed <
  `stationary_speed`, ball within 0.15 m of the target, every placer robot >= 0.05 m from the ball
  (0.5 m before a force start) (robot edge), and every opponent robot >= 0.5 m from the ball (the
  referee waits for them, GC). PLACEMENT_SUCCEEDED, failures - 1 (>= 0), and the free kick at once
  when the placer also kicks, else STOP and the restart after `prepare_time_s`. Failure (time out):
  PLACEMENT_FAILED, failures + 1, STOP; Div A after a ball-out the free kick goes to the other team
  (GC), which places next; when both failed, the referee places and the original kick stands.
- Restart from STOP (free kick / force start): after `prepare_time_s`, once the ball is
  stationary, (when the referee placed it) within tolerance of the target, and no robot is
  within 0.5 m of it, or after `max_prepare_wait_s`.
- game_events lists the events since the game last resumed (cleared by NORMAL_START,
  FORCE_START and DIRECT_FREE, as the GC does).

Fouls (detectors in `smallsize.sim.fouls`; their module docstring says when each fires)
- Counted (GC list): ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA, BOT_KICKED_BALL_TOO_FAST,
  BOT_CRASH_UNIQUE (the violator's team), BOT_CRASH_DRAWN (both teams), BOT_DRIBBLED_BALL_TOO_FAR,
  ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA, BOT_TOO_FAST_IN_STOP, DEFENDER_TOO_CLOSE_TO_KICK_POINT,
  KEEPER_HELD_BALL, BOUNDARY_CROSSING, BOT_INTERFERED_PLACEMENT (the first of a team per
  placement). Counters per team and per robot. Every 3rd counted foul of a team: MULTIPLE_FOULS
  and a yellow card (120 s of playing time, max_allowed_bots - 1 while it runs); a card while two
  are active becomes a red card (MULTIPLE_CARDS, red_cards + 1, for the rest of the match).
- Stopping (STOP, then a free kick for the other team from where the ball was when the foul
  began: dribble start, ball location otherwise): BOT_DRIBBLED_BALL_TOO_FAR,
  ATTACKER_DOUBLE_TOUCHED_BALL, KEEPER_HELD_BALL, BOUNDARY_CROSSING (during play),
  ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA (at a free kick). The first stopping event of a frame wins.
- ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA during STOP: the pending free kick / force start becomes a
  free kick for the other team at the ball; the same team's 2nd in one stoppage: HALT. (Pending
  kick-offs and penalties stay.)
- DEFENDER_IN_DEFENSE_AREA: STOP, PREPARE_PENALTY_<other team> with the ball on the penalty mark
  (goal_center_to_penalty_mark from the attacked goal), NORMAL_START after `penalty_prepare_s`.
  The penalty fails (PENALTY_KICK_FAILED, goal kick for the defenders) when 10 s pass, the ball
  goes out outside the goal, the ball moves more than 0.05 m back from its closest approach to the
  goal (turned away by the keeper or pulled back), or the attacking team commits a foul the GC
  lists for penalties; a defending-team foul of that list gives the goal.
- DEFENDER_TOO_CLOSE_TO_KICK_POINT at a kick: the kicker's timer is reset. In STOP: counted only.
- BOT_INTERFERED_PLACEMENT: +10 s placement time.
- NO_PROGRESS_IN_GAME: STOP, then FORCE_START (not counted).
- Non-stopping fouls (ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA, BOT_KICKED_BALL_TOO_FAST,
  BOT_CRASH_*): play on; remembered for goal validity.

Left out: timeouts (always 4 / 300 s), challenge flags, substitutions and the 10 s to remove a
robot after a card (only `max_allowed_bots` and the goal check use it), TOO_MANY_ROBOTS,
extra time and shoot-out, the penalty keeper/attacker position checks, the non-placing team's
distance during placement beyond the interference foul, and BOT_PUSHED_BOT / BOT_HELD_BALL /
BOT_TIPPED_OVER (human calls).
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING

import numba
import numpy as np

from smallsize.proto import ssl_gc_game_event_pb2 as ge_pb2
from smallsize.proto import ssl_gc_referee_message_pb2 as ref_pb2
from smallsize.sim.fouls import (
    FoulContext,
    FoulRules,
    default_detectors,
    make_event,
    vector_norm,
)
from smallsize.sim.placement import (
    WALL_REACH,
    beyond_wall,
    defense_area,
    goal_line_spot,
    nearest_valid_spot,
    other_team,
    own_goal_sign,
    penalty_mark,
    placement_skippable,
    touch_line_spot,
)
from smallsize.sim.truth import (
    BLUE,
    YELLOW,
    BallTouch,
    RobotCrash,
    SimTruth,
    TouchKind,
    frozen_record,
)

if TYPE_CHECKING:
    from smallsize.geom import FieldGeometry

log = logging.getLogger(__name__)

Ref = ref_pb2.Referee
GameEvent = ge_pb2.GameEvent
Point = tuple[float, float]

TEAMS = (YELLOW, BLUE)
PLAYING = frozenset(
    {Ref.NORMAL_START, Ref.FORCE_START, Ref.DIRECT_FREE_YELLOW, Ref.DIRECT_FREE_BLUE}
)
PLACEMENT = frozenset({Ref.BALL_PLACEMENT_YELLOW, Ref.BALL_PLACEMENT_BLUE})
PREPARE = frozenset(
    {
        Ref.PREPARE_KICKOFF_YELLOW,
        Ref.PREPARE_KICKOFF_BLUE,
        Ref.PREPARE_PENALTY_YELLOW,
        Ref.PREPARE_PENALTY_BLUE,
    }
)
HALVES = frozenset({Ref.NORMAL_FIRST_HALF, Ref.NORMAL_SECOND_HALF})
GAME_STAGES = frozenset(
    {
        Ref.NORMAL_FIRST_HALF_PRE,
        Ref.NORMAL_FIRST_HALF,
        Ref.NORMAL_SECOND_HALF_PRE,
        Ref.NORMAL_SECOND_HALF,
    }
)

COUNTED = frozenset(
    {
        GameEvent.KEEPER_HELD_BALL,
        GameEvent.ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA,
        GameEvent.BOT_DRIBBLED_BALL_TOO_FAR,
        GameEvent.BOT_KICKED_BALL_TOO_FAST,
        GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA,
        GameEvent.BOT_CRASH_DRAWN,
        GameEvent.BOT_CRASH_UNIQUE,
        GameEvent.BOT_TOO_FAST_IN_STOP,
        GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT,
        GameEvent.BOUNDARY_CROSSING,
        GameEvent.BOT_INTERFERED_PLACEMENT,
    }
)
NON_STOPPING = frozenset(
    {
        GameEvent.ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA,
        GameEvent.BOT_KICKED_BALL_TOO_FAST,
        GameEvent.BOT_CRASH_UNIQUE,
        GameEvent.BOT_CRASH_DRAWN,
    }
)
STOPPING_FREE_KICK = frozenset(
    {
        GameEvent.BOT_DRIBBLED_BALL_TOO_FAR,
        GameEvent.ATTACKER_DOUBLE_TOUCHED_BALL,
        GameEvent.KEEPER_HELD_BALL,
        GameEvent.BOUNDARY_CROSSING,
        GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA,
    }
)
PENALTY_VIOLATIONS = frozenset(  # [GC] isRuleViolationDuringPenalty
    {
        GameEvent.BOUNDARY_CROSSING,
        GameEvent.BOT_DRIBBLED_BALL_TOO_FAR,
        GameEvent.ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA,
        GameEvent.BOT_KICKED_BALL_TOO_FAST,
        GameEvent.BOT_CRASH_UNIQUE,
        GameEvent.BOT_CRASH_DRAWN,
    }
)

AUTOREF_ORIGIN = "smallsize-autoref"
KICK_MOVED = 0.05  # m, the ball is in play once it moved this far from the kick point (§3)
KICKOFF_TIME_S = 10.0  # s, kick-off / penalty / NORMAL_START action time (§3, §6)
MAX_GOAL_HEIGHT = 0.15  # m, a goal is invalid if the ball rose above this after the last touch
GOAL_FOUL_WINDOW_S = 2.0  # s, a non-stopping foul this recent invalidates the team's goal
PENALTY_BACK_TOLERANCE = 0.05  # m, penalty fails when the ball comes back this far from goal
TELEPORT_RETRY_S = 0.5  # s, repeat a referee placement this often while the ball is elsewhere
READY_TOLERANCE = 0.02  # m, slack on the 0.5 m ball distance before continuing from STOP
MERCY_GOALS = 10  # a team with this many goals and a lead > 1 ends the match (§2)


def _team_command(yellow_command: int, team: int) -> int:
    """PREPARE_KICKOFF_YELLOW -> _BLUE etc.: the blue command is always the yellow one + 1."""
    return yellow_command + (1 if team == BLUE else 0)


_YELLOW_COMMANDS = frozenset(
    {
        Ref.PREPARE_KICKOFF_YELLOW,
        Ref.PREPARE_PENALTY_YELLOW,
        Ref.DIRECT_FREE_YELLOW,
        Ref.INDIRECT_FREE_YELLOW,
        Ref.TIMEOUT_YELLOW,
        Ref.BALL_PLACEMENT_YELLOW,
    }
)
_BLUE_COMMANDS = frozenset(
    {
        Ref.PREPARE_KICKOFF_BLUE,
        Ref.PREPARE_PENALTY_BLUE,
        Ref.DIRECT_FREE_BLUE,
        Ref.INDIRECT_FREE_BLUE,
        Ref.TIMEOUT_BLUE,
        Ref.BALL_PLACEMENT_BLUE,
    }
)


def _command_team(command: int) -> int:
    return YELLOW if command in _YELLOW_COMMANDS else BLUE if command in _BLUE_COMMANDS else 0


@dataclass(frozen=True)
class RefereeConfig:
    """Match settings of the auto-referee. Times in s, distances in m."""

    division: str = "A"  # "A" or "B": free-kick, no-progress and keeper times, robot count
    half_duration_s: float = 300.0  # s, playing time of each half (rules: 300 s)
    # s, half-time break (rules: 300 s; a simulated match need not wait, but the teams must have
    # time to change sides at STOP speed: 12 m at 1.25 m/s)
    half_time_s: float = 12.0
    yellow_name: str = "Yellow"
    blue_name: str = "Blue"
    yellow_goalkeeper: int = 0  # robot id
    blue_goalkeeper: int = 0
    blue_team_on_positive_half: bool = False  # at kick-off of the 1st half; swaps at half time
    placement: str = "team"  # "team": the teams place; "auto": the referee teleports the ball
    yellow_can_place_ball: bool = True  # False: the referee places for this team
    blue_can_place_ball: bool = True
    first_kickoff_team: int = YELLOW  # BLUE or YELLOW
    auto_continue: bool = True  # issue the next command after the preparation time (GC auto)
    halt_time_s: float = 1.0  # s, HALT before STOP at each stage start (GC allows up to 10 s)
    prepare_time_s: float = 2.0  # s, minimum STOP time before the next command ([GC] >= 2 s)
    kickoff_prepare_s: float = 3.0  # s, PREPARE_KICKOFF time before NORMAL_START
    penalty_prepare_s: float = 3.0  # s, PREPARE_PENALTY time before NORMAL_START
    max_prepare_wait_s: float = 10.0  # s, continue anyway when robots are not ready by then
    fouls: bool = True  # run the foul detectors
    start_unix_us: int = 1_767_225_600_000_000  # Unix µs of truth.t = 0 (2026-01-01 00:00 UTC)
    max_robots: int | None = None  # robots per team on the field; None: 11 (A) / 6 (B)
    placement_time_s: float = 30.0  # s, ball placement time (§3)
    placement_topup_s: float = 10.0  # s, added per placement interference (§3)
    placement_tolerance: float = 0.15  # m, placed ball distance to the target (§3)
    stationary_speed: float = 0.1  # m/s, a ball slower than this is "stationary"
    yellow_card_s: float = 120.0  # s of playing time per yellow card (§5)
    max_placement_failures: int = 5  # failures per half before a team stops placing (§3)
    foul_rules: FoulRules = field(default_factory=FoulRules)
    source_identifier: str = "smallsize-autoref"

    def __post_init__(self) -> None:
        if self.division not in ("A", "B"):
            raise ValueError(f"division must be 'A' or 'B', got {self.division!r}")
        if self.placement not in ("team", "auto"):
            raise ValueError(f"placement must be 'team' or 'auto', got {self.placement!r}")
        if self.first_kickoff_team not in TEAMS:
            raise ValueError("first_kickoff_team must be YELLOW (1) or BLUE (2)")
        for name in (
            "half_duration_s",
            "half_time_s",
            "halt_time_s",
            "prepare_time_s",
            "kickoff_prepare_s",
            "penalty_prepare_s",
            "max_prepare_wait_s",
            "placement_time_s",
            "yellow_card_s",
        ):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be finite and >= 0, got {v}")

    @property
    def free_kick_time_s(self) -> float:
        return 5.0 if self.division == "A" else 10.0

    @property
    def robots_per_team(self) -> int:
        if self.max_robots is not None:
            return self.max_robots
        return 11 if self.division == "A" else 6


@dataclass(frozen=True)
class Restart:
    """How play resumes after the current stoppage."""

    kind: str  # "free", "force", "kickoff" or "penalty"
    team: int = 0  # the team taking it; 0 for a force start
    spot: Point | None = None  # where the ball must lie (free kick / force start)
    ball_out: bool = False  # the stoppage was a ball out of the field

    @property
    def command(self) -> int:
        if self.kind == "kickoff":
            return _team_command(Ref.PREPARE_KICKOFF_YELLOW, self.team)
        if self.kind == "penalty":
            return _team_command(Ref.PREPARE_PENALTY_YELLOW, self.team)
        if self.kind == "free":
            return _team_command(Ref.DIRECT_FREE_YELLOW, self.team)
        return Ref.FORCE_START


@dataclass(frozen=True)
class TeamStatus:
    """One team's referee record (a snapshot)."""

    name: str
    score: int
    red_cards: int
    yellow_cards: int
    yellow_card_times_s: tuple[float, ...]  # time left on each active card
    goalkeeper: int
    foul_counter: int
    fouls_by_robot: MappingProxyType  # robot id -> counted fouls
    ball_placement_failures: int
    can_place_ball: bool
    max_allowed_bots: int


@dataclass(frozen=True)
class RefereeState:
    """A snapshot of the referee (`AutoReferee.state`)."""

    t: float
    stage: int
    command: int
    command_counter: int
    next_command: int | None
    stage_time_left_s: float
    blue_team_on_positive_half: bool
    ball_in_play: bool
    restart: Restart | None  # the pending restart during a stoppage
    designated_position: Point | None  # m, during BALL_PLACEMENT
    yellow: TeamStatus
    blue: TeamStatus
    game_events: tuple[GameEvent, ...]

    def team(self, team: int) -> TeamStatus:
        return self.yellow if team == YELLOW else self.blue


@dataclass(frozen=True)
class RefereeUpdate:
    """What one frame produced."""

    message: ref_pb2.Referee  # the full Referee message of this frame
    new_events: list[GameEvent]  # game events raised in this frame
    ball_teleport: Point | None  # put the ball here, at rest, this frame (m, vision frame)
    command_changed: bool  # a new command was issued in this frame


@dataclass
class _Team:
    name: str
    goalkeeper: int
    can_place: bool
    score: int = 0
    red_cards: int = 0
    yellow_cards: int = 0
    card_times: list[float] = field(default_factory=list)
    fouls: list[GameEvent] = field(default_factory=list)
    bot_fouls: dict[int, int] = field(default_factory=dict)
    placement_failures: int = 0
    nonstop_foul_t: list[float] = field(default_factory=list)
    last_touch_t: float | None = None


@dataclass(frozen=True)
class _Touch:
    team: int
    robot_id: int
    t: float
    pos: Point
    kickoff_kick: bool  # the first touch after a kick-off's NORMAL_START


def _sub(ev: GameEvent):
    name = ev.WhichOneof("event")
    return getattr(ev, name) if name else None


def _by_team_bot(ev: GameEvent) -> tuple[int, int | None]:
    sub = _sub(ev)
    if sub is None:
        return 0, None
    team = int(sub.by_team) if "by_team" in sub.DESCRIPTOR.fields_by_name else 0
    bot = None
    for name in ("by_bot", "violator"):
        if name in sub.DESCRIPTOR.fields_by_name and sub.HasField(name):
            bot = int(getattr(sub, name))
    return team, bot


class AutoReferee:
    """Runs a match like the SSL game controller in automatic mode, with an auto-referee."""

    def __init__(
        self,
        field: FieldGeometry,
        config: RefereeConfig | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.field = field
        self.config = config or RefereeConfig()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.internal_errors = 0  # exceptions caught in update() (logged); 0 unless a bug
        cfg = self.config
        self._detectors = default_detectors()
        self._default_detectors = tuple(self._detectors)
        self._ctx: FoulContext | None = None  # the context reused with the default detectors
        self._teams = {
            YELLOW: _Team(cfg.yellow_name, cfg.yellow_goalkeeper, cfg.yellow_can_place_ball),
            BLUE: _Team(cfg.blue_name, cfg.blue_goalkeeper, cfg.blue_can_place_ball),
        }
        self._blue_positive = bool(cfg.blue_team_on_positive_half)
        self._stage = Ref.NORMAL_FIRST_HALF_PRE
        self._stage_left = 0.0
        self._command = Ref.HALT
        self._counter = 0
        self._command_t = 0.0
        self._stop_t: float | None = None
        self._stoppage = 0
        self._pending: Restart | None = Restart("kickoff", cfg.first_kickoff_team)
        self._placed = False
        self._ref_target: Point | None = None  # target of a referee placement
        self._failed_placers: list[int] = []
        self._random_placer = 0
        self._placer = 0
        self._target: Point | None = None
        self._placement_serial = 0
        self._placement_start: tuple[float, Point] = (0.0, (0.0, 0.0))
        self._interference_counted: set[int] = set()
        self._prepare_spot: Point = (0.0, 0.0)
        self._kick_kind = ""
        self._kick_team = 0
        self._kick_pos: Point = (0.0, 0.0)
        self._kick_serial = 0
        self._ball_in_play = False
        self._penalty_best = -math.inf
        self._action_left = 0.0
        self._action_active = False
        self._game_events: list[GameEvent] = []
        self._new_events: list[GameEvent] = []
        self._event_seq = 0
        self._teleport: Point | None = None
        self._last_teleport_t = -math.inf
        self._t: float | None = None
        self._ball = np.array([0.0, 0.0, field.ball_radius])
        self._ball_vel = np.zeros(3)
        self._ball_ok = False
        self._prev_ball: np.ndarray | None = None
        self._prev_ball_vel = _ZERO3
        self._last_touch: _Touch | None = None
        self._max_h = {YELLOW: 0.0, BLUE: 0.0}
        self._touched_since_restart = False
        self._crossed_half = False
        self._too_close: tuple[int, set[int]] = (-1, set())
        self._present_counts = {YELLOW: 0, BLUE: 0}
        # Who is on the field (counts, rows), kept while the roster arrays (the simulator's,
        # read-only) and the present mask stay the same: (team array, id array, mask bytes).
        self._roster: tuple | None = None
        self._rows: dict[tuple[int, int], int] = {}
        self._present_rows = np.zeros(0, np.int64)
        self._sides_key: tuple | None = None
        self._sides_cache: tuple[dict, dict, dict] = ({}, {}, {})
        # The Referee message without its per-frame fields, rebuilt when its key changes.
        self._events_version = 0  # bumped whenever game_events changes
        self._msg_key: tuple | None = None
        self._msg_static = b""
        self._manual = False
        self._first = True
        self._status = "Waiting for the kick-off"

    # ----- public ----------------------------------------------------------------------------

    def update(self, truth: SimTruth, trusted: bool = False) -> RefereeUpdate:
        """Advance to this frame and return its referee message; never raises on odd input.

        trusted: the truth comes straight from the Simulator (consistent, finite), so the
        defensive clean-up of its arrays is skipped.
        """
        self._new_events = []
        self._teleport = None
        counter = self._counter
        try:
            self._update(truth, trusted)
        except Exception:  # a referee bug must not stop the simulation; it is logged and counted
            self.internal_errors += 1
            log.exception("auto-referee failed on frame %s", getattr(truth, "frame", "?"))
        changed = self._counter != counter or self._first
        self._first = False
        try:
            msg = self._message()
        except Exception:
            self.internal_errors += 1
            log.exception("auto-referee could not build its message")
            msg = self._fallback_message()
        return frozen_record(RefereeUpdate, msg, list(self._new_events), self._teleport, changed)

    def proceed(self) -> None:
        """Manual continue (auto_continue=False): take the next waiting step at the next frame."""
        self._manual = True

    @property
    def state(self) -> RefereeState:
        return RefereeState(
            t=self._t if self._t is not None else 0.0,
            stage=self._stage,
            command=self._command,
            command_counter=self._counter,
            next_command=self._next_command(),
            stage_time_left_s=self._stage_left,
            blue_team_on_positive_half=self._blue_positive,
            ball_in_play=self._command in PLAYING and self._ball_in_play,
            restart=self._pending if self._command not in PLAYING else None,
            designated_position=self._target if self._command in PLACEMENT else None,
            yellow=self._team_status(YELLOW),
            blue=self._team_status(BLUE),
            game_events=tuple(self._game_events),
        )

    def own_goal_sign(self, team: int) -> float:
        """+1 when `team` defends the goal at +x now."""
        return own_goal_sign(team, self._blue_positive)

    # ----- frame -----------------------------------------------------------------------------

    def _update(self, truth: SimTruth, trusted: bool = False) -> None:
        t = float(truth.t) if _finite(truth.t) else (self._t or 0.0)
        if self._t is None:
            self._t = t
            self._command_t = t
        dt = max(t - self._t, 0.0)
        self._t = max(t, self._t)
        if not trusted:
            truth = _sanitize(truth)
        self._update_roster(truth)
        ball = np.asarray(truth.ball_pos, float).reshape(-1)
        vel = np.asarray(truth.ball_vel, float).reshape(-1)
        self._ball_ok = ball.size >= 3 and _finite3(ball[:3])
        if self._ball_ok:
            self._ball = ball[:3].copy()
            self._ball_vel = vel[:3].copy() if vel.size >= 3 and _finite3(vel[:3]) else _ZERO3
        self._clocks(dt)
        if self._ball_ok:
            self._track_touches(truth)
            if self.config.fouls and self._stage in GAME_STAGES and self._command != Ref.HALT:
                self._run_fouls(truth)
        self._flow(truth)
        if self._ball_ok:
            self._prev_ball = self._ball  # never changed in place, only replaced
            self._prev_ball_vel = self._ball_vel  # likewise

    def _update_roster(self, truth: SimTruth) -> None:
        """Robots on the field per team, and (team, id) -> truth row of each present robot."""
        team, rid, present = truth.robot_team, truth.robot_id, truth.robot_present
        mask = present.tobytes()
        r = self._roster
        if r is not None and r[0] is team and r[1] is rid and r[2] == mask:
            return
        counts = {t: int(np.sum(team[present] == t)) for t in TEAMS}
        present_rows = np.flatnonzero(present)
        present_rows.flags.writeable = False  # shared by the frames while it holds
        rows = {(int(team[i]), int(rid[i])): int(i) for i in present_rows}
        self._present_counts, self._rows, self._present_rows = counts, rows, present_rows
        # Only arrays nobody can change in place (the simulator's) may be remembered.
        fixed = not (team.flags.writeable or rid.flags.writeable)
        self._roster = (team, rid, mask) if fixed else None

    def _clocks(self, dt: float) -> None:
        if self._command in PLAYING and self._stage in HALVES:
            self._stage_left -= dt
            for tm in self._teams.values():
                if tm.card_times:
                    tm.card_times = [c - dt for c in tm.card_times if c - dt > 0.0]
        elif self._stage == Ref.NORMAL_HALF_TIME:
            self._stage_left -= dt
        if self._action_active:
            self._action_left -= dt

    def _track_touches(self, truth: SimTruth) -> None:
        z = float(self._ball[2])
        max_h = self._max_h
        for team in TEAMS:
            if z > max_h[team]:  # max(max_h[team], z), which keeps the first unless z is larger
                max_h[team] = z
        x = float(self._ball[0])
        if self._prev_ball is not None and float(self._prev_ball[0]) * x < 0.0:
            self._crossed_half = True
        if not truth.touches:
            return  # (most frames)
        for touch in sorted(truth.touches, key=lambda tc: tc.t):
            team = int(touch.team)
            if team not in TEAMS:
                continue
            kickoff_kick = self._kick_kind == "kickoff" and not self._touched_since_restart
            self._last_touch = _Touch(
                team, int(touch.robot_id), float(self._t), self._ball_xy(), kickoff_kick
            )
            self._max_h[team] = z
            self._teams[team].last_touch_t = self._t
            self._touched_since_restart = True
            self._crossed_half = False

    def _run_fouls(self, truth: SimTruth) -> None:
        if self._stage == Ref.NORMAL_HALF_TIME:
            return  # the teams are changing sides; nothing is judged in the break
        dets = self._detectors
        if tuple(dets) != self._default_detectors:  # detectors changed: run them all
            ctx = self._context(truth)
            for det in dets:
                for ev in det.check(truth, ctx):
                    self._on_foul(ev)
            return
        # The default detectors, each skipped in the frames where its check() can neither
        # raise nor change its memory (the conditions are its own early returns; the
        # stoppage / placement serials it syncs only grow, so a skipped sync is done later).
        (
            in_area,
            touched_in_area,
            too_fast_kick,
            crash,
            double_touch,
            dribbled,
            keeper_held,
            no_progress,
            too_fast_stop,
            too_close_kick,
            too_close_area,
            interfered,
            boundary,
        ) = dets
        ctx = self._reused_context(truth)
        playing, in_play, kind = ctx.playing, ctx.ball_in_play, ctx.kick_kind
        touches = playing and bool(truth.touches)
        stop_t = ctx.stop_t
        in_stop = (
            ctx.command == Ref.STOP
            and stop_t is not None
            and ctx.t - stop_t >= ctx.rules.stop_grace_s
        )
        at_kick = playing and not in_play
        running = playing and in_play and kind != "penalty"
        on_foul = self._on_foul
        if touches:
            for ev in in_area.check(truth, ctx):
                on_foul(ev)
        if touches or touched_in_area._repeat.active_prev:
            for ev in touched_in_area.check(truth, ctx):
                on_foul(ev)
        if touches or too_fast_kick._window:
            for ev in too_fast_kick.check(truth, ctx):
                on_foul(ev)
        if truth.crashes or crash._repeat.active_prev:
            for ev in crash.check(truth, ctx):
                on_foul(ev)
        if ctx.kick_serial != double_touch._serial or double_touch._watching:
            for ev in double_touch.check(truth, ctx):
                on_foul(ev)
        if (
            dribbled._start
            or dribbled._reported
            or (playing and np.count_nonzero(truth.robot_dribbling))
        ):
            for ev in dribbled.check(truth, ctx):
                on_foul(ev)
        if running or keeper_held._team != 0:
            for ev in keeper_held.check(truth, ctx):
                on_foul(ev)
        if running or no_progress._anchor is not None:
            for ev in no_progress.check(truth, ctx):
                on_foul(ev)
        if in_stop:
            for ev in too_fast_stop.check(truth, ctx):
                on_foul(ev)
        if in_stop or (at_kick and kind in ("free", "kickoff") and ctx.kick_team in TEAMS):
            for ev in too_close_kick.check(truth, ctx):
                on_foul(ev)
        if in_stop or (
            at_kick and kind == "free" and ctx.t - ctx.command_t >= ctx.rules.free_kick_grace_s
        ):
            for ev in too_close_area.check(truth, ctx):
                on_foul(ev)
        if ctx.placement_team in TEAMS and ctx.placement_target is not None:
            for ev in interfered.check(truth, ctx):
                on_foul(ev)
        # BoundaryCrossing raises only in the frame the ball goes over the wall; otherwise its
        # check() just remembers where the ball is.
        outside = beyond_wall(ctx.field, ctx.ball_xy)
        if outside and not boundary._outside:
            for ev in boundary.check(truth, ctx):
                on_foul(ev)
        else:
            boundary._outside = outside

    # ----- flow ------------------------------------------------------------------------------

    def _flow(self, truth: SimTruth) -> None:
        if self._stage == Ref.POST_GAME:
            return
        if self._stage == Ref.NORMAL_HALF_TIME:
            if self._stage_left <= 0.0 and self._go_manual_or_auto():
                self._stage = Ref.NORMAL_SECOND_HALF_PRE
                self._stage_left = 0.0
                self._set_command(Ref.HALT)
                self._status = "Second half: waiting for the kick-off"
            return
        cmd = self._command
        if cmd == Ref.HALT:
            if self._go(self.config.halt_time_s):
                self._set_command(Ref.STOP)
        elif not self._ball_ok:
            return
        elif cmd == Ref.STOP:
            self._flow_stop(truth)
        elif cmd in PLACEMENT:
            self._flow_placement(truth)
        elif cmd in PREPARE:
            self._flow_prepare(truth)
        elif cmd in PLAYING:
            self._flow_play(truth)

    def _go_manual_or_auto(self) -> bool:
        if self._manual:
            self._manual = False
            return True
        return self.config.auto_continue

    def _go(self, min_time: float, ready: bool = True) -> bool:
        """May the next waiting step happen now?"""
        return self._go_when(min_time, lambda _truth: ready, None)

    def _flow_stop(self, truth: SimTruth) -> None:
        r = self._pending
        if r is None:
            r = self._pending = Restart("force", 0, self._spot(self._ball_xy()))
        if r.kind in ("kickoff", "penalty"):
            if self._go(self.config.prepare_time_s):
                self._issue_restart(r)
            return
        target = r.spot if r.spot is not None else self._spot(self._ball_xy())
        ball = self._ball_xy()
        if not self._placed:
            speed = self._ball_speed()
            if placement_skippable(self.field, ball, speed, target, self.config.stationary_speed):
                self._placed = True
                self._ref_target = None
            else:
                placer = self._placing_team(r)
                # A ball on the carpet at the wall: no robot can get it out (not a chip in
                # flight over the wall, which is a boundary crossing).
                at_wall = float(self._ball[2]) < 0.05 and beyond_wall(self.field, ball, WALL_REACH)
                if placer == 0 or beyond_wall(self.field, ball) or at_wall:
                    self._placed = True
                    self._ref_target = target
                    self._teleport_ball(target)
                    self._status = "The referee places the ball"
                    return
                if self._go(self.config.prepare_time_s):
                    self._start_placement(placer, target)
                return
        if (
            self._ref_target is not None
            and _dist(self._ball_xy(), self._ref_target) > self.config.placement_tolerance
            and self._t - self._last_teleport_t >= TELEPORT_RETRY_S
        ):
            self._teleport_ball(self._ref_target)
        if self._go_when(self.config.prepare_time_s, self._stop_ready, truth):
            self._issue_restart(r)

    def _go_when(self, min_time: float, ready, truth: SimTruth) -> bool:
        """_go(min_time, ready(truth)), the (side-effect free) ready(truth) evaluated only
        when the answer depends on it."""
        if self._manual:
            self._manual = False
            return True
        if not self.config.auto_continue:
            return False
        elapsed = self._t - self._command_t
        if elapsed < min_time:
            return False
        return elapsed >= self.config.max_prepare_wait_s or ready(truth)

    def _stop_ready(self, truth: SimTruth) -> bool:
        ball = self._ball_xy()
        if self._teleport is None and self._ball_speed() >= self.config.stationary_speed:
            return False
        if self._ref_target is not None and _dist(ball, self._ref_target) > (
            self.config.placement_tolerance
        ):
            return False
        limit = self.config.foul_rules.ball_distance + self.field.max_robot_radius
        _, _, nearest = _min_distances(
            truth.robot_pos, truth.robot_team, truth.robot_present, ball[0], ball[1], 0, 0
        )
        return nearest >= limit - READY_TOLERANCE

    def _placing_team(self, r: Restart) -> int:
        if self.config.placement == "auto":
            return 0
        if self._failed_placers:
            other = other_team(self._failed_placers[-1])
            if other not in self._failed_placers and self._may_place(other):
                return other
            return 0
        preferred = r.team
        if preferred not in TEAMS:
            if self._random_placer not in TEAMS:
                self._random_placer = YELLOW if self.rng.integers(2) == 0 else BLUE
            preferred = self._random_placer
        if self._may_place(preferred):
            return preferred
        if self._may_place(other_team(preferred)):
            return other_team(preferred)
        return 0

    def _may_place(self, team: int) -> bool:
        tm = self._teams[team]
        return tm.can_place and tm.placement_failures < self.config.max_placement_failures

    def _start_placement(self, placer: int, target: Point) -> None:
        self._placer = placer
        self._target = target
        self._placement_serial += 1
        self._placement_start = (self._t, self._ball_xy())
        self._interference_counted = set()
        self._set_command(_team_command(Ref.BALL_PLACEMENT_YELLOW, placer))
        self._status = f"Ball placement by {self._teams[placer].name}"

    def _flow_placement(self, truth: SimTruth) -> None:
        r = self._pending or Restart("force")
        placer, target = self._placer, self._target or self._ball_xy()
        ball = self._ball_xy()
        dist = _dist(ball, target)
        rad = self.field.max_robot_radius
        clearance = self.config.foul_rules.ball_distance if r.kind == "force" else 0.05
        own, opp = _min_team_distances(truth, ball, placer, other_team(placer))
        if (
            self._ball_speed() < self.config.stationary_speed
            and dist <= self.config.placement_tolerance
            and own >= clearance + rad
        ):
            if opp >= self.config.foul_rules.ball_distance + rad:
                t0, start = self._placement_start
                self._emit(
                    make_event(
                        GameEvent.PLACEMENT_SUCCEEDED,
                        "placement_succeeded",
                        by_team=placer,
                        time_taken=self._t - t0,
                        precision=dist,
                        distance=_dist(start, ball),
                    ),
                    autoref=False,
                )
                tm = self._teams[placer]
                tm.placement_failures = max(tm.placement_failures - 1, 0)
                self._placed = True
                self._ref_target = None
                if r.team == placer:
                    self._issue_restart(r)
                else:
                    self._set_command(Ref.STOP)
            return
        if self._action_left <= 0.0:
            self._emit(
                make_event(
                    GameEvent.PLACEMENT_FAILED,
                    "placement_failed",
                    by_team=placer,
                    remaining_distance=dist,
                    nearest_own_bot_distance=max(own - rad, 0.0) if math.isfinite(own) else None,
                ),
                autoref=False,
            )
            self._teams[placer].placement_failures += 1
            self._failed_placers.append(placer)
            if self.config.division == "A" and r.ball_out and r.kind == "free":
                self._pending = dataclasses.replace(r, team=other_team(placer))
            self._placed = False
            self._set_command(Ref.STOP)
            self._status = f"Ball placement by {self._teams[placer].name} failed"

    def _flow_prepare(self, truth: SimTruth) -> None:
        spot = self._prepare_spot
        ball = self._ball_xy()
        at_spot = _dist(ball, spot) <= KICK_MOVED and self._ball_speed() < 0.5
        if not at_spot and self._t - self._last_teleport_t >= TELEPORT_RETRY_S:
            self._teleport_ball(spot)
        kickoff = self._command in (Ref.PREPARE_KICKOFF_YELLOW, Ref.PREPARE_KICKOFF_BLUE)
        if kickoff:
            ready = self._kickoff_ready if at_spot else _never
            min_time = self.config.kickoff_prepare_s
        else:
            ready = _always if at_spot else _never
            min_time = self.config.penalty_prepare_s
        if self._go_when(min_time, ready, truth):
            team = _command_team(self._command)
            self._set_command(Ref.NORMAL_START)
            self._begin_kick("kickoff" if kickoff else "penalty", team)
            if not kickoff:
                self._penalty_best = self._penalty_progress()

    def _kickoff_ready(self, truth: SimTruth) -> bool:
        """Every robot in its own half, but the kicking team may stand in the centre circle."""
        verdict = _kickoff_verdict(
            truth.robot_pos,
            truth.robot_team,
            truth.robot_present,
            _command_team(self._command),
            self.own_goal_sign(YELLOW),
            self.own_goal_sign(BLUE),
            self.field.center_circle_radius,
            self.field.max_robot_radius - READY_TOLERANCE,
        )
        if verdict >= 0:
            return verdict == 1
        return self._kickoff_ready_exact(truth)  # a robot on the circle's edge

    def _kickoff_ready_exact(self, truth: SimTruth) -> bool:
        rows = np.flatnonzero(truth.robot_present)
        team, pos = truth.robot_team[rows], truth.robot_pos[rows]
        in_circle = (team == _command_team(self._command)) & (
            np.hypot(pos[:, 0], pos[:, 1]) <= self.field.center_circle_radius
        )
        sign = np.where(team == BLUE, self.own_goal_sign(BLUE), self.own_goal_sign(YELLOW))
        short = sign * pos[:, 0] < self.field.max_robot_radius - READY_TOLERANCE
        return not (((team == YELLOW) | (team == BLUE)) & ~in_circle & short).any()

    def _flow_play(self, truth: SimTruth) -> None:
        if not self._ball_in_play:
            moved = _dist(self._ball_xy(), self._kick_pos) >= KICK_MOVED
            timed_out = self._action_active and self._action_left < 0.0
            if moved or (timed_out and self._kick_kind != "penalty"):
                self._ball_in_play = True
        if self._check_ball_out():
            return
        if self._kick_kind == "penalty":
            if self._ball_in_play:
                progress = self._penalty_progress()
                self._penalty_best = max(self._penalty_best, progress)
                if progress < self._penalty_best - PENALTY_BACK_TOLERANCE:
                    self._penalty_failed("The ball moved away from the goal")
                    return
            if self._action_active and self._action_left < 0.0:
                self._penalty_failed("Time run out")
                return
        elif self._stage in HALVES and self._stage_left <= 0.0:
            self._end_half()

    def _penalty_progress(self) -> float:
        attacked = -self.own_goal_sign(self._kick_team) if self._kick_team in TEAMS else 1.0
        return attacked * float(self._ball[0])

    # ----- ball out and goals ----------------------------------------------------------------

    def _check_ball_out(self) -> bool:
        """Detect a goal or the ball leaving the field; True when the game was stopped."""
        f = self.field
        r = f.ball_radius
        p1 = self._ball
        p0 = self._prev_ball if self._prev_ball is not None else p1
        lx, ly = f.half_length + r, f.half_width + r
        out_x, out_y = abs(p1[0]) > lx, abs(p1[1]) > ly
        if not (out_x or out_y):
            return False
        s_x = _crossing(p0[0], p1[0], math.copysign(lx, p1[0])) if out_x else math.inf
        s_y = _crossing(p0[1], p1[1], math.copysign(ly, p1[1])) if out_y else math.inf
        if out_x and s_x <= s_y:
            c = p0 + s_x * (p1 - p0)
            goal_sign = math.copysign(1.0, p1[0])
            if abs(c[1]) < f.goal_width / 2.0 and c[2] < f.goal_height:
                self._goal(goal_sign, c)
            elif self._kick_kind == "penalty":
                self._penalty_failed("The ball left the field")
            else:
                self._goal_line_out(goal_sign, c)
        else:
            c = p0 + s_y * (p1 - p0)
            if self._kick_kind == "penalty":
                self._penalty_failed("The ball left the field")
            else:
                self._touch_line_out(c)
        return True

    def _goal(self, goal_sign: float, c: np.ndarray) -> None:
        conceding = BLUE if self.own_goal_sign(BLUE) == goal_sign else YELLOW
        scorer = other_team(conceding)
        lt = self._last_touch
        penalty = self._kick_kind == "penalty"
        n_bots = self._robots_on_field(scorer)
        tm = self._teams[scorer]
        values = dict(
            by_team=scorer,
            kicking_team=lt.team if lt else None,
            kicking_bot=lt.robot_id if lt else None,
            location=(float(c[0]), float(c[1])),
            kick_location=lt.pos if lt else None,
            max_ball_height=self._max_h[scorer],
            num_robots_by_team=n_bots,
            last_touch_by_team=self._us(tm.last_touch_t) if tm.last_touch_t is not None else None,
        )
        self._emit(make_event(GameEvent.POSSIBLE_GOAL, "possible_goal", **values))
        reason = ""
        if n_bots > self._max_allowed(scorer):
            reason = (
                f"Scoring team had {n_bots} robots on the field, but only "
                f"{self._max_allowed(scorer)} were allowed."
            )
        elif not penalty and self._max_h[scorer] > MAX_GOAL_HEIGHT:
            reason = (
                f"Ball exceeded max ball height of {MAX_GOAL_HEIGHT} with {self._max_h[scorer]:.3f}"
            )
        elif any(self._t - tf <= GOAL_FOUL_WINDOW_S for tf in tm.nonstop_foul_t):
            reason = "Scoring team committed a non-stopping foul in the last 2 s"
        if reason:
            self._emit(
                make_event(GameEvent.INVALID_GOAL, "invalid_goal", message=reason, **values),
                autoref=False,
            )
            self._status = f"Invalid goal: {reason}"
            if penalty:
                self._penalty_failed(reason, emit=False)
            else:
                self._goal_line_out(goal_sign, c, emit=False)
            return
        self._emit(
            make_event(GameEvent.GOAL, "goal", message="Valid and auto approved", **values),
            autoref=False,
        )
        tm.score += 1
        self._status = f"Goal for {tm.name}"
        self._stop(Restart("kickoff", conceding))
        scores = sorted(t.score for t in self._teams.values())
        if scores[1] >= MERCY_GOALS and scores[1] - scores[0] > 1:
            self._end_match()

    def _goal_line_out(self, goal_sign: float, c: np.ndarray, emit: bool = True) -> None:
        defender = BLUE if self.own_goal_sign(BLUE) == goal_sign else YELLOW
        attacker = other_team(defender)
        lt = self._last_touch
        by = lt.team if lt else 0
        loc = (float(c[0]), float(c[1]))
        y_sign = math.copysign(1.0, c[1])
        if (
            self.config.division == "B"
            and emit
            and lt
            and by == attacker
            and self._crossed_half
            and not lt.kickoff_kick
        ):
            self._emit(
                make_event(
                    GameEvent.AIMLESS_KICK,
                    "aimless_kick",
                    by_team=by,
                    by_bot=lt.robot_id,
                    location=loc,
                    kick_location=lt.pos,
                )
            )
            self._status = "Aimless kick"
            self._stop(Restart("free", defender, self._spot(lt.pos), ball_out=True))
            return
        if by == defender:
            team_for, spot = attacker, goal_line_spot(self.field, goal_sign, y_sign, False)
        else:
            team_for, spot = defender, goal_line_spot(self.field, goal_sign, y_sign, True)
        if emit:
            self._emit(
                make_event(
                    GameEvent.BALL_LEFT_FIELD_GOAL_LINE,
                    "ball_left_field_goal_line",
                    by_team=by,
                    by_bot=lt.robot_id if lt else None,
                    location=loc,
                )
            )
            self._status = "Ball left the field over the goal line"
        self._stop(Restart("free", self._ball_out_taker(team_for), spot, ball_out=True))

    def _touch_line_out(self, c: np.ndarray) -> None:
        lt = self._last_touch
        by = lt.team if lt else 0
        loc = (float(c[0]), float(c[1]))
        self._emit(
            make_event(
                GameEvent.BALL_LEFT_FIELD_TOUCH_LINE,
                "ball_left_field_touch_line",
                by_team=by,
                by_bot=lt.robot_id if lt else None,
                location=loc,
            )
        )
        self._status = "Ball left the field over the touch line"
        spot = touch_line_spot(self.field, loc[0], math.copysign(1.0, loc[1]))
        if by not in TEAMS:
            self._stop(Restart("force", 0, spot, ball_out=True))
        else:
            self._stop(Restart("free", self._ball_out_taker(other_team(by)), spot, ball_out=True))

    def _ball_out_taker(self, team: int) -> int:
        """Div A: a team that reached the placement-failure limit loses its ball-out kicks."""
        if (
            self.config.division == "A"
            and self._teams[team].placement_failures >= self.config.max_placement_failures
        ):
            return other_team(team)
        return team

    def _penalty_failed(self, reason: str, emit: bool = True) -> None:
        kicker = self._kick_team if self._kick_team in TEAMS else YELLOW
        defender = other_team(kicker)
        ball = self._ball_xy()
        if emit:
            self._emit(
                make_event(
                    GameEvent.PENALTY_KICK_FAILED,
                    "penalty_kick_failed",
                    by_team=kicker,
                    location=ball,
                    reason=reason,
                ),
                autoref=False,
            )
        self._status = f"Penalty kick failed: {reason}"
        spot = goal_line_spot(
            self.field, self.own_goal_sign(defender), math.copysign(1.0, ball[1]), True
        )
        self._stop(Restart("free", defender, spot))

    # ----- fouls -----------------------------------------------------------------------------

    def _on_foul(self, ev: GameEvent) -> None:
        kind = ev.type
        team, bot = _by_team_bot(ev)
        playing = self._command in PLAYING
        if (
            kind == GameEvent.BOUNDARY_CROSSING
            and not playing
            and not (self._pending is not None and self._pending.ball_out)
        ):
            return  # over the wall after a goal or a foul: not a kick out of the field
        self._emit(ev)
        if kind == GameEvent.BOT_CRASH_DRAWN:
            sub = ev.bot_crash_drawn
            self._count(YELLOW, sub.bot_yellow if sub.HasField("bot_yellow") else None, ev)
            self._count(BLUE, sub.bot_blue if sub.HasField("bot_blue") else None, ev)
            for tm in self._teams.values():
                tm.nonstop_foul_t.append(self._t)
        elif kind == GameEvent.BOT_INTERFERED_PLACEMENT:
            self._action_left += self.config.placement_topup_s
            if team not in self._interference_counted:
                self._interference_counted.add(team)
                self._count(team, bot, ev)
        elif kind in COUNTED and team in TEAMS:
            self._count(team, bot, ev)
        if kind in NON_STOPPING and team in TEAMS:
            self._teams[team].nonstop_foul_t.append(self._t)
        if playing and self._kick_kind == "penalty" and kind in PENALTY_VIOLATIONS:
            if team == self._kick_team or kind == GameEvent.BOT_CRASH_DRAWN:
                self._penalty_failed(f"Rule violation: {GameEvent.Type.Name(kind)}")
            elif team == other_team(self._kick_team):
                self._penalty_goal()
            return
        if kind == GameEvent.DEFENDER_IN_DEFENSE_AREA:
            if playing and team in TEAMS:
                self._status = "Defender in defense area: penalty kick"
                self._stop(Restart("penalty", other_team(team)))
        elif kind == GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA and not playing:
            self._attacker_too_close_in_stop(team)
        elif kind in STOPPING_FREE_KICK:
            if playing:
                spot = self._foul_spot(ev)
                self._status = f"{GameEvent.Type.Name(kind)}: free kick"
                restart_team = other_team(team)
                if restart_team in TEAMS:
                    self._stop(Restart("free", restart_team, spot))
                else:
                    self._stop(Restart("force", 0, spot))
                if kind == GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA:
                    self._too_close = (self._stoppage, {team})
        elif kind == GameEvent.NO_PROGRESS_IN_GAME:
            if playing:
                self._status = "No progress: force start"
                self._stop(Restart("force", 0, self._spot(self._ball_xy())))
        elif (
            kind == GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT
            and playing
            and not self._ball_in_play
            and self._kick_kind in ("free", "kickoff")
        ):
            self._action_left = (
                self.config.free_kick_time_s if self._kick_kind == "free" else KICKOFF_TIME_S
            )

    def _attacker_too_close_in_stop(self, team: int) -> None:
        stoppage, teams = self._too_close
        if stoppage != self._stoppage:
            teams = set()
        if team in teams:
            self._status = "Attacker too close to the defense area again: HALT"
            self._set_command(Ref.HALT)
        teams.add(team)
        self._too_close = (self._stoppage, teams)
        r = self._pending
        if r is not None and r.kind in ("free", "force") and other_team(team) in TEAMS:
            self._pending = Restart("free", other_team(team), self._spot(self._ball_xy()))
            self._placed = False
            self._ref_target = None
            self._failed_placers = []

    def _penalty_goal(self) -> None:
        scorer = self._kick_team
        conceding = other_team(scorer)
        self._emit(
            make_event(
                GameEvent.GOAL,
                "goal",
                by_team=scorer,
                message="Rule violation by the defending team",
            ),
            autoref=False,
        )
        self._teams[scorer].score += 1
        self._status = f"Goal for {self._teams[scorer].name} (penalty)"
        self._stop(Restart("kickoff", conceding))

    def _foul_spot(self, ev: GameEvent) -> Point:
        sub = _sub(ev)
        for name in ("start", "ball_location", "location"):
            if sub is not None and name in sub.DESCRIPTOR.fields_by_name and sub.HasField(name):
                v = getattr(sub, name)
                return self._spot((v.x, v.y))
        return self._spot(self._ball_xy())

    def _count(self, team: int, bot: int | None, ev: GameEvent) -> None:
        if team not in TEAMS:
            return
        tm = self._teams[team]
        tm.fouls.append(ev)
        if bot is not None:
            tm.bot_fouls[int(bot)] = tm.bot_fouls.get(int(bot), 0) + 1
        if len(tm.fouls) % 3 == 0:
            mf = make_event(GameEvent.MULTIPLE_FOULS, "multiple_fouls", by_team=team)
            for caused in tm.fouls[-3:]:
                mf.multiple_fouls.caused_game_events.add().CopyFrom(caused)
            self._emit(mf, autoref=False)
            self._card(team)

    def _card(self, team: int) -> None:
        tm = self._teams[team]
        if len(tm.card_times) >= 2:
            self._emit(
                make_event(GameEvent.MULTIPLE_CARDS, "multiple_cards", by_team=team), autoref=False
            )
            tm.red_cards += 1
            self._status = f"Red card for {tm.name}"
        else:
            tm.yellow_cards += 1
            tm.card_times.append(self.config.yellow_card_s)
            self._status = f"Yellow card for {tm.name}"

    # ----- commands --------------------------------------------------------------------------

    def _set_command(self, command: int) -> None:
        if command in (Ref.STOP, Ref.HALT) and self._command in PLAYING:
            self._stoppage += 1
        self._command = command
        self._counter += 1
        self._command_t = self._t
        self._stop_t = self._t if command == Ref.STOP else None
        if command in PLACEMENT:
            self._start_action(self.config.placement_time_s)
        elif command in (Ref.DIRECT_FREE_YELLOW, Ref.DIRECT_FREE_BLUE):
            self._start_action(self.config.free_kick_time_s)
        elif command in PREPARE or command == Ref.NORMAL_START:
            self._start_action(KICKOFF_TIME_S)
        else:
            self._action_active = False
            self._action_left = 0.0
        if command in PLAYING:
            self._game_events = []
            self._events_version += 1
            if self._stage == Ref.NORMAL_FIRST_HALF_PRE:
                self._stage, self._stage_left = Ref.NORMAL_FIRST_HALF, self.config.half_duration_s
            elif self._stage == Ref.NORMAL_SECOND_HALF_PRE:
                self._stage, self._stage_left = (
                    Ref.NORMAL_SECOND_HALF,
                    self.config.half_duration_s,
                )

    def _start_action(self, seconds: float) -> None:
        self._action_active = True
        self._action_left = seconds

    def _stop(self, restart: Restart) -> None:
        self._pending = restart
        self._placed = False
        self._ref_target = None
        self._failed_placers = []
        self._random_placer = 0
        self._end_kick()
        self._set_command(Ref.STOP)

    def _end_kick(self) -> None:
        self._kick_kind = ""
        self._kick_team = 0
        self._ball_in_play = False

    def _issue_restart(self, r: Restart) -> None:
        if self._stage in HALVES and self._stage_left <= 0.0 and r.kind != "penalty":
            self._end_half()
            return
        if r.kind == "kickoff":
            self._prepare_spot = (0.0, 0.0)
            self._teleport_ball(self._prepare_spot)
            self._set_command(r.command)
            self._status = f"Kick-off for {self._teams[r.team].name}"
        elif r.kind == "penalty":
            self._prepare_spot = penalty_mark(self.field, self.own_goal_sign(r.team))
            self._teleport_ball(self._prepare_spot)
            self._set_command(r.command)
            self._status = f"Penalty kick for {self._teams[r.team].name}"
        elif r.kind == "free" and r.team in TEAMS:
            self._set_command(r.command)
            self._begin_kick("free", r.team)
            self._status = f"Free kick for {self._teams[r.team].name}"
        else:
            self._set_command(Ref.FORCE_START)
            self._begin_kick("force", 0)
            self._ball_in_play = True
            self._status = "Force start"
        if self._command not in PREPARE:
            self._pending = None

    def _begin_kick(self, kind: str, team: int) -> None:
        self._kick_kind = kind
        self._kick_team = team
        self._kick_pos = self._ball_xy()
        self._ball_in_play = False
        self._kick_serial += 1
        self._touched_since_restart = False
        self._crossed_half = False
        z = self.field.ball_radius if self._teleport is not None else float(self._ball[2])
        self._max_h = {YELLOW: z, BLUE: z}
        self._pending = None

    def _end_half(self) -> None:
        self._end_kick()
        self._pending = None
        if self._stage == Ref.NORMAL_FIRST_HALF:
            self._stage = Ref.NORMAL_HALF_TIME
            self._stage_left = self.config.half_time_s
            self._blue_positive = not self._blue_positive
            for tm in self._teams.values():
                tm.placement_failures = 0
            self._pending = Restart("kickoff", other_team(self.config.first_kickoff_team))
            # STOP, not HALT: the teams change sides during the break (at STOP speed).
            self._set_command(Ref.STOP)
            self._status = "Half time"
        else:
            self._end_match()

    def _end_match(self) -> None:
        self._end_kick()
        self._pending = None
        self._stage = Ref.POST_GAME
        self._stage_left = 0.0
        self._set_command(Ref.HALT)
        self._status = "Match over"

    # ----- helpers ---------------------------------------------------------------------------

    def _teleport_ball(self, spot: Point) -> None:
        self._teleport = (float(spot[0]), float(spot[1]))
        self._last_teleport_t = self._t
        if self._stop_t is not None:
            self._stop_t = self._t  # the robots get STOP's grace to clear the new spot

    def _ball_xy(self) -> Point:
        if self._teleport is not None:
            return self._teleport
        return (float(self._ball[0]), float(self._ball[1]))

    def _ball_speed(self) -> float:
        return 0.0 if self._teleport is not None else vector_norm(self._ball_vel)

    def _spot(self, p: Point) -> Point:
        return nearest_valid_spot(self.field, p)

    def _robots_on_field(self, team: int) -> int:
        # Every present robot counts (no substitution areas are modelled).
        return self._present_counts.get(team, 0)

    def _max_allowed(self, team: int) -> int:
        tm = self._teams[team]
        return max(self.config.robots_per_team - len(tm.card_times) - tm.red_cards, 0)

    def _us(self, t: float) -> int:
        return max(int(self.config.start_unix_us + round(t * 1e6)), 0)

    def _emit(self, ev: GameEvent, autoref: bool = True) -> None:
        self._event_seq += 1
        ev.id = f"{self._event_seq:06d}"
        ev.created_timestamp = self._us(self._t or 0.0)
        del ev.origin[:]
        if autoref:
            ev.origin.append(AUTOREF_ORIGIN)
        self._game_events.append(ev)
        self._events_version += 1
        self._new_events.append(ev)

    def _sides(self) -> tuple[dict, dict, dict]:
        """Own goal sign, own defense area and goalkeeper of each team (cached: they change
        only at half time, or when a keeper is changed)."""
        key = (self._blue_positive, self._teams[YELLOW].goalkeeper, self._teams[BLUE].goalkeeper)
        if key != self._sides_key:
            signs = {team: self.own_goal_sign(team) for team in TEAMS}
            areas = {team: defense_area(self.field, s) for team, s in signs.items()}
            keepers = {team: tm.goalkeeper for team, tm in self._teams.items()}
            self._sides_cache, self._sides_key = (signs, areas, keepers), key
        return self._sides_cache

    def _context(self, truth: SimTruth) -> FoulContext:
        signs, areas, keepers = self._sides()
        lt = self._last_touch
        placing = self._command in PLACEMENT
        return FoulContext(
            field=self.field,
            rules=self.config.foul_rules,
            t=self._t,
            division=self.config.division,
            command=self._command,
            command_t=self._command_t,
            stop_t=self._stop_t,
            stoppage=self._stoppage,
            playing=self._command in PLAYING,
            ball_in_play=self._ball_in_play,
            kick_kind=self._kick_kind,
            kick_team=self._kick_team,
            kick_serial=self._kick_serial,
            own_sign=signs,
            defense_areas=areas,
            keeper=keepers,
            present=self._present_rows,
            placement_team=self._placer if placing else 0,
            placement_target=self._target if placing else None,
            placement_serial=self._placement_serial,
            prev_ball_vel=self._prev_ball_vel,
            last_touch=(lt.team, lt.robot_id) if lt else None,
            rows=self._rows,
            ball_xy=(float(truth.ball_pos[0]), float(truth.ball_pos[1])),
        )

    def _reused_context(self, truth: SimTruth) -> FoulContext:
        """_context(truth) for the default detectors (none keeps the context past its check):
        one object, its fields set anew each frame."""
        ctx = self._ctx
        if ctx is None:
            ctx = self._ctx = self._context(truth)
            return ctx
        ctx.own_sign, ctx.defense_areas, ctx.keeper = self._sides()
        lt = self._last_touch
        command = self._command
        placing = command in PLACEMENT
        ctx.field = self.field
        ctx.rules = self.config.foul_rules
        ctx.division = self.config.division
        ctx.t = self._t
        ctx.command = command
        ctx.command_t = self._command_t
        ctx.stop_t = self._stop_t
        ctx.stoppage = self._stoppage
        ctx.playing = command in PLAYING
        ctx.ball_in_play = self._ball_in_play
        ctx.kick_kind = self._kick_kind
        ctx.kick_team = self._kick_team
        ctx.kick_serial = self._kick_serial
        ctx.present = self._present_rows
        ctx.placement_team = self._placer if placing else 0
        ctx.placement_target = self._target if placing else None
        ctx.placement_serial = self._placement_serial
        ctx.prev_ball_vel = self._prev_ball_vel
        ctx.last_touch = (lt.team, lt.robot_id) if lt else None
        ctx.rows = self._rows
        pos = truth.ball_pos
        ctx.ball_xy = (float(pos[0]), float(pos[1]))
        return ctx

    def _next_command(self) -> int | None:
        if self._command in PREPARE:
            return Ref.NORMAL_START
        if (
            self._pending is not None
            and self._command not in PLAYING
            and (self._stage not in (Ref.POST_GAME,))
        ):
            return self._pending.command
        return None

    def _team_status(self, team: int) -> TeamStatus:
        tm = self._teams[team]
        return TeamStatus(
            name=tm.name,
            score=tm.score,
            red_cards=tm.red_cards,
            yellow_cards=tm.yellow_cards,
            yellow_card_times_s=tuple(tm.card_times),
            goalkeeper=tm.goalkeeper,
            foul_counter=len(tm.fouls),
            fouls_by_robot=MappingProxyType(dict(tm.bot_fouls)),
            ball_placement_failures=tm.placement_failures,
            can_place_ball=self._may_place(team) and self.config.placement == "team",
            max_allowed_bots=self._max_allowed(team),
        )

    def _fill_team(self, info: ref_pb2.Referee.TeamInfo, team: int) -> None:
        """Everything of a TeamInfo but yellow_card_times (they run down every frame)."""
        tm = self._teams[team]
        info.name = tm.name
        info.score = tm.score
        info.red_cards = tm.red_cards
        info.yellow_cards = tm.yellow_cards
        info.timeouts = 4
        info.timeout_time = 300_000_000
        info.goalkeeper = max(int(tm.goalkeeper), 0)
        info.foul_counter = len(tm.fouls)
        info.ball_placement_failures = tm.placement_failures
        info.ball_placement_failures_reached = (
            tm.placement_failures >= self.config.max_placement_failures
        )
        info.can_place_ball = self._may_place(team) and self.config.placement == "team"
        info.max_allowed_bots = self._max_allowed(team)

    def _message_key(self) -> tuple:
        """What the message holds besides its per-frame fields (timestamps, clocks, cards)."""
        y, b = self._teams[YELLOW], self._teams[BLUE]
        return (
            self.config,
            self._stage,
            self._command,
            self._counter,
            self._command_t,
            self._target,
            self._blue_positive,
            self._pending,
            self._events_version,
            self._status,
            y.name,
            y.score,
            y.red_cards,
            y.yellow_cards,
            y.goalkeeper,
            len(y.fouls),
            y.placement_failures,
            y.can_place,
            len(y.card_times),
            b.name,
            b.score,
            b.red_cards,
            b.yellow_cards,
            b.goalkeeper,
            len(b.fouls),
            b.placement_failures,
            b.can_place,
            len(b.card_times),
        )

    def _static_message(self) -> ref_pb2.Referee:
        m = Ref()
        m.source_identifier = self.config.source_identifier
        m.stage = self._stage
        m.command = self._command
        m.command_counter = self._counter
        m.command_timestamp = self._us(self._command_t)
        self._fill_team(m.yellow, YELLOW)
        self._fill_team(m.blue, BLUE)
        if self._command in PLACEMENT and self._target is not None:
            m.designated_position.x = self._target[0] * 1000.0
            m.designated_position.y = self._target[1] * 1000.0
        m.blue_team_on_positive_half = self._blue_positive
        nxt = self._next_command()
        if nxt is not None:
            m.next_command = nxt
        m.game_events.extend(self._game_events)
        m.status_message = self._status
        return m

    def _message(self) -> ref_pb2.Referee:
        """A new message each frame: the cached static part (parsing its bytes is cheaper than
        copying the message) plus the clocks."""
        key = self._message_key()
        if key != self._msg_key:
            self._msg_static = self._static_message().SerializePartialToString()
            self._msg_key = key
        m = Ref.FromString(self._msg_static)
        m.packet_timestamp = self._us(self._t if self._t is not None else 0.0)
        m.stage_time_left = int(round(self._stage_left * 1e6))
        m.current_action_time_remaining = (
            int(round(self._action_left * 1e6)) if self._action_active else 0
        )
        teams = self._teams
        if times := teams[YELLOW].card_times:
            m.yellow.yellow_card_times.extend([max(int(round(c * 1e6)), 0) for c in times])
        if times := teams[BLUE].card_times:
            m.blue.yellow_card_times.extend([max(int(round(c * 1e6)), 0) for c in times])
        return m

    def _fallback_message(self) -> ref_pb2.Referee:
        m = Ref(
            packet_timestamp=self._us(self._t or 0.0),
            stage=self._stage,
            command=self._command,
            command_counter=self._counter,
            command_timestamp=self._us(self._command_t),
        )
        for info, name in ((m.yellow, self.config.yellow_name), (m.blue, self.config.blue_name)):
            info.name = name
            info.score = info.red_cards = info.yellow_cards = info.goalkeeper = 0
            info.timeouts = 4
            info.timeout_time = 300_000_000
        m.yellow.score = self._teams[YELLOW].score
        m.blue.score = self._teams[BLUE].score
        return m


# ---------------------------------------------------------------------------------------------


_ZERO3 = np.zeros(3)
_ZERO3.flags.writeable = False


def _finite3(a: np.ndarray) -> bool:
    x, y, z = a.tolist()
    return math.isfinite(x) and math.isfinite(y) and math.isfinite(z)


@numba.njit(cache=True)
def _kickoff_verdict(pos, team, present, kicker, sign_yellow, sign_blue, radius, limit):
    """AutoReferee._kickoff_ready_exact compiled: 1 ready, 0 not ready, -1 undecided (a robot
    whose centre-circle test is too close to call without numpy's hypot)."""
    undecided = False
    r2 = radius * radius
    for i in range(team.size):
        if not present[i]:
            continue
        tm = team[i]
        if tm != YELLOW and tm != BLUE:
            continue
        sign = sign_blue if tm == BLUE else sign_yellow
        if not sign * pos[i, 0] < limit:
            continue  # in its own half
        if tm != kicker:
            return 0
        d2 = pos[i, 0] * pos[i, 0] + pos[i, 1] * pos[i, 1]
        if d2 > r2 * (1.0 + 1e-9):
            return 0  # short and outside the circle
        if d2 >= r2 * (1.0 - 1e-9):
            undecided = True
    return -1 if undecided else 1


def _always(truth: SimTruth) -> bool:
    return True


def _never(truth: SimTruth) -> bool:
    return False


def _finite(v) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def _dist(a: Point, b: Point) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def _crossing(a: float, b: float, line: float) -> float:
    """Fraction of the way from a to b at which the value reaches `line` (clipped to [0, 1])."""
    if b == a:
        return 1.0
    return min(max((line - a) / (b - a), 0.0), 1.0)


def _min_robot_distance(truth: SimTruth, p: Point, team: int | None = None) -> float:
    """Smallest robot-centre distance to p (of `team`, or of all robots); inf without robots."""
    rows = np.flatnonzero(truth.robot_present)
    if team is not None:
        rows = rows[truth.robot_team[rows] == team]
    if rows.size == 0:
        return math.inf
    d = np.hypot(truth.robot_pos[rows, 0] - p[0], truth.robot_pos[rows, 1] - p[1])
    return float(d.min())


@numba.njit(cache=True)
def _min_distances(pos, team, present, px, py, a, b):
    """(_min_robot_distance to (px, py) of team a, of team b, of every robot) compiled: the
    same np.hypot of the same differences (numba calls the C library's hypot, as numpy does),
    the same minimum (a NaN distance gives NaN, as ndarray.min does)."""
    best = np.array([np.inf, np.inf, np.inf])
    nan = np.array([False, False, False])
    for i in range(team.size):
        if not present[i]:
            continue
        d = np.hypot(pos[i, 0] - px, pos[i, 1] - py)
        k = 0 if team[i] == a else 1 if team[i] == b else -1
        for j in (k, 2):
            if j < 0:
                continue
            if d != d:
                nan[j] = True
            elif d < best[j]:
                best[j] = d
    for j in range(3):
        if nan[j]:
            best[j] = np.nan
    return best[0], best[1], best[2]


def _min_team_distances(truth: SimTruth, p: Point, a: int, b: int) -> tuple[float, float]:
    """(_min_robot_distance(truth, p, a), _min_robot_distance(truth, p, b))."""
    da, db, _ = _min_distances(
        truth.robot_pos, truth.robot_team, truth.robot_present, p[0], p[1], a, b
    )
    return da, db


def _well_formed(truth: SimTruth) -> bool:
    """The common case: the simulator's own, consistent, finite truth (no copy needed)."""
    pos, vel = truth.robot_pos, truth.robot_vel
    if not (isinstance(pos, np.ndarray) and isinstance(vel, np.ndarray)):
        return False
    n = pos.shape[0]
    return (
        pos.shape == (n, 2)
        and vel.shape == (n, 2)
        and all(
            isinstance(a, np.ndarray) and a.shape == (n,)
            for a in (
                truth.robot_team,
                truth.robot_id,
                truth.robot_present,
                truth.robot_dribbling,
                truth.robot_heading,
                truth.robot_omega,
            )
        )
        and bool(np.isfinite(pos).all())
        and bool(np.isfinite(vel).all())
        and bool(((truth.robot_team == YELLOW) | (truth.robot_team == BLUE)).all())
        and all(
            isinstance(tc, BallTouch) and _finite(tc.t) and _finite(tc.speed)
            for tc in truth.touches
        )
        and all(isinstance(cr, RobotCrash) for cr in truth.crashes)
    )


def _sanitize(truth: SimTruth) -> SimTruth:
    """The same truth with inconsistent or non-finite robot rows marked absent."""
    if _well_formed(truth):
        return truth
    try:
        team = np.asarray(truth.robot_team).reshape(-1).astype(int)
        n = team.size
        rid = np.asarray(truth.robot_id).reshape(-1).astype(int)
        present = np.asarray(truth.robot_present, bool).reshape(-1)
        pos = np.asarray(truth.robot_pos, float).reshape(n, 2)
        vel = np.asarray(truth.robot_vel, float).reshape(n, 2)
        dribbling = np.asarray(truth.robot_dribbling, bool).reshape(-1)
        if rid.size != n or present.size != n:
            raise ValueError("robot arrays disagree")
        if dribbling.size != n:
            dribbling = np.zeros(n, bool)
        present = present & np.all(np.isfinite(pos), axis=1) & np.all(np.isfinite(vel), axis=1)
        present &= (team == YELLOW) | (team == BLUE)
    except (TypeError, ValueError):
        n = 0
        team = rid = np.zeros(0, int)
        present = dribbling = np.zeros(0, bool)
        pos = vel = np.zeros((0, 2))
    heading = np.asarray(getattr(truth, "robot_heading", np.zeros(n)), float).reshape(-1)
    omega = np.asarray(getattr(truth, "robot_omega", np.zeros(n)), float).reshape(-1)
    return dataclasses.replace(
        truth,
        robot_team=team,
        robot_id=rid,
        robot_present=present,
        robot_pos=pos,
        robot_vel=vel,
        robot_dribbling=dribbling,
        robot_heading=heading if heading.size == n else np.zeros(n),
        robot_omega=omega if omega.size == n else np.zeros(n),
        touches=tuple(
            tc
            for tc in (truth.touches or ())
            if getattr(tc, "team", None) in TEAMS
            and isinstance(getattr(tc, "kind", None), TouchKind)
            and _finite(getattr(tc, "t", None))
            and _finite(getattr(tc, "speed", None))
        ),
        crashes=tuple(cr for cr in (truth.crashes or ()) if isinstance(cr, RobotCrash)),
    )


__all__ = [
    "AutoReferee",
    "RefereeConfig",
    "RefereeState",
    "RefereeUpdate",
    "Restart",
    "TeamStatus",
]
