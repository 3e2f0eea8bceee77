"""Foul detectors of the auto-referee: one small class per rule (ssl-rules §3, §5).

Each detector has `check(truth, ctx) -> list[GameEvent]` and keeps only the memory its rule needs
(who was already reported this stoppage, where a dribble started, ...). It reports; it does not
decide. The referee (`smallsize.sim.referee`) counts the fouls, gives the cards and applies the
consequence of each event (stop, penalty, timer reset, play on).

Distances to robots are from the robot's edge (radius `field.max_robot_radius`), as the rules
measure them: "0.5 m from the ball" means the robot centre is < 0.5 + 0.09 m from the ball centre.

What each detector raises, and when:

- BOT_TOO_FAST_IN_STOP: during STOP, after 2 s of STOP, a robot faster than 1.5 m/s. Once per
  robot per stoppage, and at most one per team every 2 s.
- DEFENDER_TOO_CLOSE_TO_KICK_POINT: (a) at an opponent free kick or kick-off (after its
  NORMAL_START), before the ball is in play, a robot of the defending team closer than 0.5 m to
  the ball: at most one per team every 2 s (the referee resets the kicker's timer). (b) In STOP,
  after 2 s of STOP, any robot closer than 0.5 m to the ball, reported with this same event type
  for the robot's own team (the GC has no STOP-distance event): once per robot per stoppage, at
  most one per team every 2 s.
- DEFENDER_IN_DEFENSE_AREA: while the game is on, a non-keeper touches the ball while entirely
  (its whole disc) inside its own defense area.
- ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA: while the game is on, a robot touches the ball while its
  disc overlaps the opponent defense area. Raised again only after that robot stopped touching or
  2 s passed.
- ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA: in STOP (after 2 s of STOP) or at a free kick before the
  ball is in play (after 2 s of the free kick), a robot's edge closer than 0.2 m to the opponent
  defense area. Once per robot per stoppage, at most one per team every 2 s.
- BOT_KICKED_BALL_TOO_FAST: while the game is on, a kick or chip whose ball speed (3D; the touch's
  `speed` or the ball velocity in the 0.1 s after the kick, whichever is larger) exceeds 6.5 m/s;
  or a plain contact after which the ball is faster than 6.5 m/s and faster than before. Once per
  kick.
- BOT_DRIBBLED_BALL_TOO_FAR: while the game is on and `robot_dribbling` stays true, the ball got
  more than 1.0 m (straight line) from where it was when the dribbling contact began. Once per
  contact; the contact ends when `robot_dribbling` turns false.
- BOT_CRASH_UNIQUE / BOT_CRASH_DRAWN: a `RobotCrash` between robots of different teams with a
  closing speed > 1.5 m/s, any time except HALT. The faster robot is at fault; DRAWN when the two
  speeds differ by < 0.3 m/s. Per pair: again only after the contact ended or 2 s passed.
- ATTACKER_DOUBLE_TOUCHED_BALL: after a free kick or kick-off, the kicker (the first robot of the
  kicking team that touched the ball) touches it again, once the ball is in play, before any other
  robot touched it: either a new contact after a frame without contact, or one continuous
  contact (not a kick or chip) that carried the ball more than 0.05 m. A ball put in play by the
  timeout without any touch has no kicker.
- BOUNDARY_CROSSING: the ball goes outside the field walls (its centre past the wall line), by the
  last robot that touched it. Once each time the ball goes over; not during ball placement or
  prepare.
- NO_PROGRESS_IN_GAME: the ball in play (not during a penalty, not inside a defense area) stayed
  within 0.1 m of one point (the GC's tolerance) for 5 s (Div A) / 10 s (Div B).
- KEEPER_HELD_BALL: the ball in play stayed inside one defense area for 5 s (A) / 10 s (B); by the
  team that owns the area.
- BOT_INTERFERED_PLACEMENT: during BALL_PLACEMENT, a robot of the other team within 0.5 m of the
  ball-to-target segment for more than 2 s. Once per robot per placement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numba
import numpy as np

from smallsize.proto import ssl_gc_game_event_pb2 as ge_pb2
from smallsize.proto import ssl_gc_referee_message_pb2 as ref_pb2
from smallsize.sim.placement import Box, beyond_wall, other_team, point_segment_distance
from smallsize.sim.truth import BLUE, YELLOW, SimTruth, TouchKind

if TYPE_CHECKING:
    from smallsize.geom import FieldGeometry

GameEvent = ge_pb2.GameEvent
Ref = ref_pb2.Referee

RobotKey = tuple[int, int]  # (team, robot id)


@dataclass(frozen=True)
class FoulRules:
    """Thresholds of the rules (ssl-rules §3, §5); SI units."""

    stop_speed: float = 1.5  # m/s, max robot speed in STOP
    stop_grace_s: float = 2.0  # s, STOP rules apply only after this long in STOP
    ball_distance: float = 0.5  # m, robot edge to ball in STOP and for defenders at a free kick
    defense_area_distance: float = 0.2  # m, attacker edge to opponent defense area in STOP
    free_kick_grace_s: float = 2.0  # s, attacker-to-defense-area grace at a free kick
    max_ball_speed: float = 6.5  # m/s (3D), kicked-too-fast limit
    kick_window_s: float = 0.1  # s, after a kick the ball speed is still the kick's
    dribble_distance: float = 1.0  # m, max straight-line dribbling distance
    crash_speed: float = 1.5  # m/s, closing speed that makes a collision a foul
    crash_drawn_diff: float = 0.3  # m/s, speeds closer than this: both at fault
    repeat_s: float = 2.0  # s, a foul is raised again only after this (or once it cleared)
    double_touch_distance: float = 0.05  # m, continuous kicker contact longer than this
    no_progress_distance: float = 0.1  # m, ball moving less than this is "no progress" (GC)
    no_progress_a_s: float = 5.0  # s, Div A no-progress time
    no_progress_b_s: float = 10.0  # s, Div B
    keeper_held_a_s: float = 5.0  # s, Div A: ball in a defense area longer than this
    keeper_held_b_s: float = 10.0  # s, Div B
    placement_clearance: float = 0.5  # m, the non-placing team keeps off the ball-target segment
    placement_interference_s: float = 2.0  # s, longer than this inside is interference


@dataclass(slots=True)
class FoulContext:
    """What the detectors need to know about the game beyond the physical truth.

    The referee builds one every frame (not frozen: that makes it several times cheaper to
    build); detectors only read it.
    """

    field: FieldGeometry
    rules: FoulRules
    t: float
    division: str  # "A" or "B"
    command: int  # Referee.Command
    command_t: float  # when the current command was issued
    stop_t: float | None  # when STOP (or its last ball teleport) began; None unless STOP
    stoppage: int  # increments each time the game stops
    playing: bool  # NORMAL_START, FORCE_START or DIRECT_FREE_*: robots may play the ball
    ball_in_play: bool  # the restart is over: the ball is in play
    kick_kind: str  # "free", "kickoff", "penalty", "force" or "" for the current restart
    kick_team: int  # team of the current free kick / kick-off / penalty, 0 if none
    kick_serial: int  # increments with every free kick, kick-off and penalty
    own_sign: dict[int, float]  # team -> +1 if its own goal is at +x
    defense_areas: dict[int, Box]  # team -> its own defense area
    keeper: dict[int, int]  # team -> goalkeeper id
    present: np.ndarray  # truth rows of the robots on the field, ascending
    placement_team: int = 0  # team placing the ball, 0 unless BALL_PLACEMENT
    placement_target: tuple[float, float] | None = None
    placement_serial: int = 0  # increments with every BALL_PLACEMENT command
    prev_ball_vel: np.ndarray = field(default_factory=lambda: np.zeros(3))  # previous frame
    last_touch: RobotKey | None = None  # the robot that touched the ball last (before now)
    rows: dict[RobotKey, int] = field(default_factory=dict)  # present robots -> truth row
    # The ball's (x, y) of the truth being judged, computed once per frame by the referee;
    # None: the detectors read it from the truth themselves.
    ball_xy: tuple[float, float] | None = None

    @property
    def robot_radius(self) -> float:
        return self.field.max_robot_radius

    @property
    def prev_ball_speed(self) -> float:
        """m/s, 3D, in the previous frame (computed only when a detector asks)."""
        return vector_norm(self.prev_ball_vel)


class FoulDetector(Protocol):
    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]: ...


# ---------------------------------------------------------------------------------------------
# helpers


def _num(v):
    if isinstance(v, str):
        return v
    if isinstance(v, bool | np.bool_):
        return bool(v)
    if isinstance(v, int | np.integer):
        return int(v)
    return float(v)


def make_event(kind: int, field_name: str, **values) -> GameEvent:
    """A GameEvent of `kind` with its `field_name` sub-message set from `values`.

    Tuples become Vector2 (m); None values are skipped.
    """
    ev = GameEvent()
    ev.type = kind
    sub = getattr(ev, field_name)
    sub.SetInParent()
    for k, v in values.items():
        if v is None:
            continue
        if isinstance(v, tuple | list | np.ndarray):
            vec = getattr(sub, k)
            vec.x, vec.y = float(v[0]), float(v[1])
        else:
            setattr(sub, k, _num(v))
    return ev


def _xy(a) -> tuple[float, float]:
    return (float(a[0]), float(a[1]))


def vector_norm(v) -> float:
    """float(np.linalg.norm(v)): for a float64 vector the same dot product and square root,
    without numpy's Python-level wrappers."""
    if isinstance(v, np.ndarray) and v.dtype == np.float64 and v.ndim == 1:
        return math.sqrt(v.dot(v))
    return float(np.linalg.norm(v))


def _ball(truth: SimTruth, ctx: FoulContext) -> tuple[float, float]:
    """The ball's (x, y): the context's copy when the referee made one (the same floats)."""
    b = ctx.ball_xy
    return b if b is not None else _xy(truth.ball_pos)


# Compiled pre-selections: only the robots they return go on to a detector's exact test (the
# same scalar arithmetic as before); the slack makes them keep every robot it could accept.
_SLACK = 1e-6


@numba.njit(cache=True)
def _select_near(pos, rows, ax, ay, bx, by, limit):
    """The rows (in order) whose robot centre lies within `limit` of segment a-b (a point when
    a == b), widened by the slack."""
    out = np.empty(rows.size, np.int64)
    k = 0
    vx, vy = bx - ax, by - ay
    n2 = vx * vx + vy * vy
    reach = (limit + _SLACK) ** 2 if limit + _SLACK > 0 else -1.0
    for i in rows:
        px, py = pos[i, 0] - ax, pos[i, 1] - ay
        s = min(max((px * vx + py * vy) / n2, 0.0), 1.0) if n2 >= 1e-18 else 0.0
        dx, dy = px - s * vx, py - s * vy
        if dx * dx + dy * dy < reach:
            out[k] = i
            k += 1
    return out[:k]


@numba.njit(cache=True)
def _select_near_box(pos, team, rows, boxes, limit):
    """The rows (in order) whose robot centre lies within `limit` (widened by the slack) of
    boxes[0] (x_min, x_max, y_min, y_max) for a YELLOW robot, boxes[1] for a BLUE one; inside a
    box always (its distance is 0, whatever the limit). A NaN box selects nobody."""
    out = np.empty(rows.size, np.int64)
    k = 0
    reach = (max(limit, 0.0) + _SLACK) ** 2
    for i in rows:
        b = 0 if team[i] == YELLOW else 1 if team[i] == BLUE else -1
        if b < 0 or np.isnan(boxes[b, 0]):
            continue
        x, y = pos[i, 0], pos[i, 1]
        dx = max(boxes[b, 0] - x, 0.0, x - boxes[b, 1])
        dy = max(boxes[b, 2] - y, 0.0, y - boxes[b, 3])
        if dx * dx + dy * dy < reach:
            out[k] = i
            k += 1
    return out[:k]


def _rows_nearer_than(truth: SimTruth, rows: np.ndarray, p, limit: float) -> np.ndarray:
    """The rows (in order) whose robot centre may lie closer than `limit` to p."""
    pos = np.asarray(truth.robot_pos, float)
    return _select_near(pos, rows, p[0], p[1], p[0], p[1], limit)


def _rows_near_segment(truth: SimTruth, rows: np.ndarray, a, b, limit: float) -> np.ndarray:
    """The rows (in order) whose robot centre may lie closer than `limit` to segment a-b."""
    pos = np.asarray(truth.robot_pos, float)
    return _select_near(pos, rows, a[0], a[1], b[0], b[1], limit)


def _rows_near_opponent_area(
    truth: SimTruth, rows: np.ndarray, areas: dict[int, Box], limit: float
) -> np.ndarray:
    """The rows (in order) whose robot centre may lie within `limit` of the opponent's area."""
    boxes = np.full((2, 4), np.nan)
    for k, opp in enumerate((BLUE, YELLOW)):  # the area a YELLOW (BLUE) robot must keep off
        if (area := areas.get(opp)) is not None:
            boxes[k] = area.x_min, area.x_max, area.y_min, area.y_max
    pos = np.asarray(truth.robot_pos, float)
    return _select_near_box(pos, np.asarray(truth.robot_team, np.int64), rows, boxes, limit)


class _TeamLimiter:
    """At most one report per team every `period` seconds (the rules' 2 s per-team grace)."""

    def __init__(self) -> None:
        self.last: dict[int, float] = {}

    def allow(self, team: int, t: float, period: float) -> bool:
        return t - self.last.get(team, -math.inf) >= period

    def mark(self, team: int, t: float) -> None:
        self.last[team] = t


class _PerStoppage:
    """A set of robots already reported, cleared whenever the stoppage changes."""

    def __init__(self) -> None:
        self.stoppage = -1
        self.done: set[RobotKey] = set()

    def sync(self, stoppage: int) -> None:
        if stoppage != self.stoppage:
            self.stoppage = stoppage
            self.done = set()


class _Repeat:
    """Non-stopping fouls: raise again only after the condition cleared or `period` passed."""

    def __init__(self) -> None:
        self.last: dict[object, float] = {}
        self.active_prev: set[object] = set()
        self.active_now: set[object] = set()

    def hit(self, key: object, t: float, period: float) -> bool:
        self.active_now.add(key)
        fresh = key not in self.active_prev
        if fresh or t - self.last.get(key, -math.inf) >= period:
            self.last[key] = t
            return True
        return False

    def end_frame(self) -> None:
        self.active_prev, self.active_now = self.active_now, set()


def _in_stop_after_grace(ctx: FoulContext) -> bool:
    return (
        ctx.command == Ref.STOP
        and ctx.stop_t is not None
        and ctx.t - ctx.stop_t >= ctx.rules.stop_grace_s
    )


# ---------------------------------------------------------------------------------------------
# detectors


class BotTooFastInStop:
    def __init__(self) -> None:
        self._seen = _PerStoppage()
        self._team = _TeamLimiter()

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        self._seen.sync(ctx.stoppage)
        if not _in_stop_after_grace(ctx):
            return []
        out = []
        rows = ctx.present
        vel = np.asarray(truth.robot_vel, float)[rows]
        for i in rows[np.hypot(vel[:, 0], vel[:, 1]) > ctx.rules.stop_speed - _SLACK]:
            key = (int(truth.robot_team[i]), int(truth.robot_id[i]))
            speed = float(np.hypot(*truth.robot_vel[i]))
            if speed <= ctx.rules.stop_speed or key in self._seen.done:
                continue
            if not self._team.allow(key[0], ctx.t, ctx.rules.repeat_s):
                continue
            self._seen.done.add(key)
            self._team.mark(key[0], ctx.t)
            out.append(
                make_event(
                    GameEvent.BOT_TOO_FAST_IN_STOP,
                    "bot_too_fast_in_stop",
                    by_team=key[0],
                    by_bot=key[1],
                    location=_xy(truth.robot_pos[i]),
                    speed=speed,
                )
            )
        return out


class DefenderTooCloseToKickPoint:
    def __init__(self) -> None:
        self._seen = _PerStoppage()
        self._team = _TeamLimiter()

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        self._seen.sync(ctx.stoppage)
        at_kick = (
            ctx.playing
            and not ctx.ball_in_play
            and ctx.kick_kind in ("free", "kickoff")
            and ctx.kick_team in (YELLOW, BLUE)
        )
        in_stop = _in_stop_after_grace(ctx)
        if not (at_kick or in_stop):
            return []
        limit = ctx.rules.ball_distance + ctx.robot_radius
        ball = _ball(truth, ctx)
        # The closest offender of each team.
        closest: dict[int, tuple[float, int]] = {}
        for i in _rows_nearer_than(truth, ctx.present, ball, limit):
            team, rid = int(truth.robot_team[i]), int(truth.robot_id[i])
            if at_kick and team == ctx.kick_team:
                continue
            if in_stop and (team, rid) in self._seen.done:
                continue
            d = math.hypot(truth.robot_pos[i][0] - ball[0], truth.robot_pos[i][1] - ball[1])
            if d < limit and (team not in closest or d < closest[team][0]):
                closest[team] = (d, i)
        out = []
        for team, (d, i) in sorted(closest.items()):
            if not self._team.allow(team, ctx.t, ctx.rules.repeat_s):
                continue
            self._team.mark(team, ctx.t)
            rid = int(truth.robot_id[i])
            if in_stop:
                self._seen.done.add((team, rid))
            out.append(
                make_event(
                    GameEvent.DEFENDER_TOO_CLOSE_TO_KICK_POINT,
                    "defender_too_close_to_kick_point",
                    by_team=team,
                    by_bot=rid,
                    location=_xy(truth.robot_pos[i]),
                    distance=max(d - ctx.robot_radius, 0.0),
                )
            )
        return out


def _touching(truth: SimTruth, ctx: FoulContext):
    """(touch, row) for each touch of a present robot this frame, in time order."""
    if not truth.touches:
        return []
    out = []
    for touch in sorted(truth.touches, key=lambda x: x.t):
        row = ctx.rows.get((int(touch.team), int(touch.robot_id)))
        if row is not None:
            out.append((touch, row))
    return out


class DefenderInDefenseArea:
    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        if not ctx.playing:
            return []
        out = []
        for touch, i in _touching(truth, ctx):
            team, rid = int(touch.team), int(touch.robot_id)
            if team not in ctx.defense_areas or ctx.keeper.get(team) == rid:
                continue
            depth = ctx.defense_areas[team].depth(_xy(truth.robot_pos[i]))
            if depth >= ctx.robot_radius:  # the whole disc is inside
                out.append(
                    make_event(
                        GameEvent.DEFENDER_IN_DEFENSE_AREA,
                        "defender_in_defense_area",
                        by_team=team,
                        by_bot=rid,
                        location=_xy(truth.robot_pos[i]),
                        distance=depth + ctx.robot_radius,
                    )
                )
                break  # one per frame: it stops the game
        return out


class AttackerTouchedBallInDefenseArea:
    def __init__(self) -> None:
        self._repeat = _Repeat()

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        out = []
        if ctx.playing:
            for touch, i in _touching(truth, ctx):
                team, rid = int(touch.team), int(touch.robot_id)
                opp = other_team(team)
                if opp not in ctx.defense_areas:
                    continue
                pos = _xy(truth.robot_pos[i])
                area = ctx.defense_areas[opp]
                if area.distance(pos) >= ctx.robot_radius:  # disc does not overlap the area
                    continue
                if self._repeat.hit((team, rid), ctx.t, ctx.rules.repeat_s):
                    out.append(
                        make_event(
                            GameEvent.ATTACKER_TOUCHED_BALL_IN_DEFENSE_AREA,
                            "attacker_touched_ball_in_defense_area",
                            by_team=team,
                            by_bot=rid,
                            location=pos,
                            distance=max(area.depth(pos) + ctx.robot_radius, 0.0),
                        )
                    )
        self._repeat.end_frame()
        return out


class AttackerTooCloseToDefenseArea:
    def __init__(self) -> None:
        self._seen = _PerStoppage()
        self._team = _TeamLimiter()

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        self._seen.sync(ctx.stoppage)
        at_free_kick = (
            ctx.playing
            and not ctx.ball_in_play
            and ctx.kick_kind == "free"
            and ctx.t - ctx.command_t >= ctx.rules.free_kick_grace_s
        )
        if not (_in_stop_after_grace(ctx) or at_free_kick):
            return []
        out = []
        ball = _ball(truth, ctx)
        reach = ctx.rules.defense_area_distance + ctx.robot_radius
        for i in _rows_near_opponent_area(truth, ctx.present, ctx.defense_areas, reach):
            team, rid = int(truth.robot_team[i]), int(truth.robot_id[i])
            opp = other_team(team)
            if opp not in ctx.defense_areas or (team, rid) in self._seen.done:
                continue
            pos = _xy(truth.robot_pos[i])
            edge = ctx.defense_areas[opp].distance(pos) - ctx.robot_radius
            if ctx.defense_areas[opp].contains(pos):
                edge = -ctx.defense_areas[opp].depth(pos) - ctx.robot_radius
            if edge >= ctx.rules.defense_area_distance:
                continue
            if not self._team.allow(team, ctx.t, ctx.rules.repeat_s):
                continue
            self._team.mark(team, ctx.t)
            self._seen.done.add((team, rid))
            out.append(
                make_event(
                    GameEvent.ATTACKER_TOO_CLOSE_TO_DEFENSE_AREA,
                    "attacker_too_close_to_defense_area",
                    by_team=team,
                    by_bot=rid,
                    location=pos,
                    distance=edge,
                    ball_location=ball,
                )
            )
        return out


class BotKickedBallTooFast:
    def __init__(self) -> None:
        self._window: dict[RobotKey, float] = {}  # kicker -> time of its kick, while watched

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        if not ctx.playing:
            self._window.clear()
            return []
        touches = _touching(truth, ctx)
        if not touches and not self._window:
            return []  # nothing kicked, nothing watched
        limit = ctx.rules.max_ball_speed
        ball_speed = vector_norm(truth.ball_vel)
        out = []
        if touches:  # a new touch ends the watch on earlier kicks by other robots
            keys = {(int(t.team), int(t.robot_id)) for t, _ in touches}
            self._window = {k: v for k, v in self._window.items() if k in keys}
        reported: set[RobotKey] = set()
        for touch, i in touches:
            key = (int(touch.team), int(touch.robot_id))
            if key in reported:
                continue
            if touch.kind in (TouchKind.KICK, TouchKind.CHIP):
                speed = max(float(touch.speed), ball_speed)
                if speed > limit:
                    reported.add(key)
                    self._window.pop(key, None)
                    out.append(self._event(key, truth, i, speed, touch.kind == TouchKind.CHIP))
                else:
                    self._window[key] = ctx.t
            elif ball_speed > limit and ball_speed > ctx.prev_ball_speed + 0.1:
                reported.add(key)
                out.append(self._event(key, truth, i, ball_speed, False))
        for key, t0 in list(self._window.items()):
            if key in reported:
                continue
            if ctx.t - t0 > ctx.rules.kick_window_s:
                del self._window[key]
            elif ball_speed > limit and key in ctx.rows:
                del self._window[key]
                out.append(self._event(key, truth, ctx.rows[key], ball_speed, False))
        return out

    @staticmethod
    def _event(key, truth, i, speed, chipped) -> GameEvent:
        return make_event(
            GameEvent.BOT_KICKED_BALL_TOO_FAST,
            "bot_kicked_ball_too_fast",
            by_team=key[0],
            by_bot=key[1],
            location=_xy(truth.ball_pos),
            initial_ball_speed=speed,
            chipped=chipped,
        )


class BotDribbledBallTooFar:
    def __init__(self) -> None:
        self._start: dict[RobotKey, tuple[float, float]] = {}
        self._reported: set[RobotKey] = set()

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        if not ctx.playing:
            self._start.clear()
            self._reported.clear()
            return []
        dribbling = np.asarray(truth.robot_dribbling, bool)
        if not self._start and not np.count_nonzero(dribbling):
            return []  # nobody dribbles now or did last frame
        rows = ctx.present
        rows = rows[rows < dribbling.size]
        rows = rows[dribbling[rows]]
        if rows.size == 0 and not self._start:
            return []  # nobody dribbles now or did last frame
        ball = _ball(truth, ctx)
        now: set[RobotKey] = set()
        out = []
        for i in rows:
            key = (int(truth.robot_team[i]), int(truth.robot_id[i]))
            now.add(key)
            start = self._start.setdefault(key, ball)
            d = math.hypot(ball[0] - start[0], ball[1] - start[1])
            if d > ctx.rules.dribble_distance and key not in self._reported:
                self._reported.add(key)
                out.append(
                    make_event(
                        GameEvent.BOT_DRIBBLED_BALL_TOO_FAR,
                        "bot_dribbled_ball_too_far",
                        by_team=key[0],
                        by_bot=key[1],
                        start=start,
                        end=ball,
                    )
                )
        for key in list(self._start):
            if key not in now:
                del self._start[key]
                self._reported.discard(key)
        return out


class BotCrash:
    def __init__(self) -> None:
        self._repeat = _Repeat()

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        out = []
        n = len(truth.robot_team)
        if ctx.command != Ref.HALT:
            for crash in truth.crashes:
                a, b = int(crash.index_a), int(crash.index_b)
                if not (0 <= a < n and 0 <= b < n) or a == b:
                    continue
                ta, tb = int(truth.robot_team[a]), int(truth.robot_team[b])
                if ta == tb or {ta, tb} != {YELLOW, BLUE}:
                    continue
                if not (truth.robot_present[a] and truth.robot_present[b]):
                    continue
                closing = float(crash.closing_speed)
                if not closing > ctx.rules.crash_speed:
                    continue
                ka = (ta, int(truth.robot_id[a]))
                kb = (tb, int(truth.robot_id[b]))
                if not self._repeat.hit(tuple(sorted((ka, kb))), ctx.t, ctx.rules.repeat_s):
                    continue
                sa, sb = float(crash.speed_a), float(crash.speed_b)
                diff = abs(sa - sb)
                loc = _xy(crash.location)
                if diff < ctx.rules.crash_drawn_diff:
                    ky, kbl = (ka, kb) if ta == YELLOW else (kb, ka)
                    out.append(
                        make_event(
                            GameEvent.BOT_CRASH_DRAWN,
                            "bot_crash_drawn",
                            bot_yellow=ky[1],
                            bot_blue=kbl[1],
                            location=loc,
                            crash_speed=closing,
                            speed_diff=diff,
                        )
                    )
                else:
                    violator, victim = (ka, kb) if sa > sb else (kb, ka)
                    out.append(
                        make_event(
                            GameEvent.BOT_CRASH_UNIQUE,
                            "bot_crash_unique",
                            by_team=violator[0],
                            violator=violator[1],
                            victim=victim[1],
                            location=loc,
                            crash_speed=closing,
                            speed_diff=diff,
                        )
                    )
        self._repeat.end_frame()
        return out


class AttackerDoubleTouchedBall:
    def __init__(self) -> None:
        self._serial = -1
        self._watching = False
        self._kicker: RobotKey | None = None
        self._released = False
        self._contact_start: tuple[float, float] | None = None

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        if ctx.kick_serial != self._serial:
            self._serial = ctx.kick_serial
            self._watching = ctx.kick_kind in ("free", "kickoff")
            self._kicker = None
            self._released = False
            self._contact_start = None
        if not self._watching or not ctx.playing:
            self._watching = False
            return []
        ball = _ball(truth, ctx)
        touches = _touching(truth, ctx)
        keys = [(int(t.team), int(t.robot_id)) for t, _ in touches]
        if self._kicker is None:
            if ctx.ball_in_play:
                self._watching = False  # in play by timeout, untouched: there is no kicker
                return []
            if not keys:
                return []
            if keys[0][0] != ctx.kick_team:
                self._watching = False  # the opponents touched first: nothing to watch
                return []
            self._kicker = keys[0]
            self._contact_start = ball
            return []
        if any(k != self._kicker for k in keys):
            self._watching = False
            return []
        kicker_kinds = [t.kind for t, _ in touches]
        if not kicker_kinds:
            if ctx.ball_in_play:
                self._released = True
            self._contact_start = None
            return []
        if not ctx.ball_in_play:
            return []
        double = False
        if self._released:
            double = True
        elif any(k in (TouchKind.KICK, TouchKind.CHIP) for k in kicker_kinds):
            self._contact_start = ball
        else:
            start = self._contact_start or ball
            self._contact_start = start
            if math.hypot(ball[0] - start[0], ball[1] - start[1]) > (
                ctx.rules.double_touch_distance
            ):
                double = True
        if not double:
            return []
        self._watching = False
        return [
            make_event(
                GameEvent.ATTACKER_DOUBLE_TOUCHED_BALL,
                "attacker_double_touched_ball",
                by_team=self._kicker[0],
                by_bot=self._kicker[1],
                location=ball,
            )
        ]


class BoundaryCrossing:
    def __init__(self) -> None:
        self._outside = False

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        ball = _ball(truth, ctx)
        was, self._outside = self._outside, beyond_wall(ctx.field, ball)
        if not self._outside or was:
            return []  # raised once, when the ball goes over the wall
        if ctx.command not in (Ref.STOP, Ref.HALT) and not ctx.playing:
            return []
        team = ctx.last_touch[0] if ctx.last_touch else 0
        return [
            make_event(
                GameEvent.BOUNDARY_CROSSING,
                "boundary_crossing",
                by_team=team,
                location=ball,
            )
        ]


class NoProgressInGame:
    def __init__(self) -> None:
        self._anchor: tuple[float, float] | None = None
        self._since = 0.0

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        if not (ctx.playing and ctx.ball_in_play) or ctx.kick_kind == "penalty":
            self._anchor = None
            return []
        ball = _ball(truth, ctx)
        if any(a.contains(ball) for a in ctx.defense_areas.values()):
            self._anchor = None  # a ball held in a defense area is KEEPER_HELD_BALL (GC)
            return []
        if (
            self._anchor is None
            or math.hypot(ball[0] - self._anchor[0], ball[1] - self._anchor[1])
            > ctx.rules.no_progress_distance
        ):
            self._anchor, self._since = ball, ctx.t
            return []
        limit = ctx.rules.no_progress_a_s if ctx.division == "A" else ctx.rules.no_progress_b_s
        waited = ctx.t - self._since
        if waited < limit:
            return []
        self._anchor = None
        return [
            make_event(
                GameEvent.NO_PROGRESS_IN_GAME,
                "no_progress_in_game",
                location=ball,
                time=waited,
            )
        ]


class KeeperHeldBall:
    def __init__(self) -> None:
        self._team = 0
        self._since = 0.0

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        if not (ctx.playing and ctx.ball_in_play) or ctx.kick_kind == "penalty":
            self._team = 0
            return []
        ball = _ball(truth, ctx)
        owner = next((t for t, a in sorted(ctx.defense_areas.items()) if a.contains(ball)), 0)
        if owner != self._team:
            self._team, self._since = owner, ctx.t
            return []
        if owner == 0:
            return []
        limit = ctx.rules.keeper_held_a_s if ctx.division == "A" else ctx.rules.keeper_held_b_s
        held = ctx.t - self._since
        if held < limit:
            return []
        self._team = 0
        return [
            make_event(
                GameEvent.KEEPER_HELD_BALL,
                "keeper_held_ball",
                by_team=owner,
                location=ball,
                duration=held,
            )
        ]


class BotInterferedPlacement:
    def __init__(self) -> None:
        self._serial = -1
        self._inside_since: dict[RobotKey, float] = {}
        self._reported: set[RobotKey] = set()

    def check(self, truth: SimTruth, ctx: FoulContext) -> list[GameEvent]:
        if ctx.placement_serial != self._serial:
            self._serial = ctx.placement_serial
            self._inside_since.clear()
            self._reported.clear()
        if ctx.placement_team not in (YELLOW, BLUE) or ctx.placement_target is None:
            return []
        ball = _ball(truth, ctx)
        limit = ctx.rules.placement_clearance + ctx.robot_radius
        out = []
        inside: set[RobotKey] = set()
        rows = ctx.present
        for i in _rows_near_segment(truth, rows, ball, ctx.placement_target, limit):
            team = int(truth.robot_team[i])
            if team == ctx.placement_team:
                continue
            key = (team, int(truth.robot_id[i]))
            pos = _xy(truth.robot_pos[i])
            if point_segment_distance(pos, ball, ctx.placement_target) >= limit:
                continue
            inside.add(key)
            since = self._inside_since.setdefault(key, ctx.t)
            if ctx.t - since > ctx.rules.placement_interference_s and key not in self._reported:
                self._reported.add(key)
                out.append(
                    make_event(
                        GameEvent.BOT_INTERFERED_PLACEMENT,
                        "bot_interfered_placement",
                        by_team=team,
                        by_bot=key[1],
                        location=pos,
                    )
                )
        for key in list(self._inside_since):
            if key not in inside:
                del self._inside_since[key]
        return out


def default_detectors() -> list[FoulDetector]:
    """One detector per rule, in the order the referee runs them."""
    return [
        DefenderInDefenseArea(),
        AttackerTouchedBallInDefenseArea(),
        BotKickedBallTooFast(),
        BotCrash(),
        AttackerDoubleTouchedBall(),
        BotDribbledBallTooFar(),
        KeeperHeldBall(),
        NoProgressInGame(),
        BotTooFastInStop(),
        DefenderTooCloseToKickPoint(),
        AttackerTooCloseToDefenseArea(),
        BotInterferedPlacement(),
        BoundaryCrossing(),
    ]


__all__ = [
    "AttackerDoubleTouchedBall",
    "AttackerTooCloseToDefenseArea",
    "AttackerTouchedBallInDefenseArea",
    "BotCrash",
    "BotDribbledBallTooFar",
    "BotInterferedPlacement",
    "BotKickedBallTooFast",
    "BotTooFastInStop",
    "BoundaryCrossing",
    "DefenderInDefenseArea",
    "DefenderTooCloseToKickPoint",
    "FoulContext",
    "FoulDetector",
    "FoulRules",
    "KeeperHeldBall",
    "NoProgressInGame",
    "default_detectors",
    "make_event",
]
