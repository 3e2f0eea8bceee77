"""World predicates: the facts the playbook's APPLICABLE and DONE lines are written with.

`WorldPredicates` is built once per team. Once per frame the team calls ``update(world, game)``;
``evaluator()`` is the ``evaluate(name, args) -> bool`` callback `PlaySelector.update` takes
(bound through `PredicateRegistry.bind`, so a registered predicate without an implementation is
an error at construction, not a silent False in a match); ``debug()`` is what the viewer shows.
The contract for each name is its doc string in `smallsize.strategy.defaults`; the definitions
below make those precise. Frame: team-normalized (our goal at -x, we attack +x), SI units.

Game state (exactly one holds; `smallsize.strategy.game_states.game_state_name`)
    halt, stop, normal_play, team_timeout, our_/their_kickoff, our_/their_freekick,
    our_/their_penalty, our_/their_ball_placement, from `GameState.phase` and `GameState.ours`.
    A prepare phase and its NORMAL_START are one state (our_kickoff covers both); a sided phase
    without a side reads as stop. The game-state layer turns a restart into normal play once its
    ball is in play, so e.g. our_freekick ends when the kick has moved the ball.

Possession (`PossessionTracker`, with hysteresis so that it does not flicker frame to frame)
    Each frame each team *claims* the ball when
      - perception reports one of its robots as the carrier (the dribbler holds the ball); this
        counts at once, or
      - its nearest robot's centre is within ``gain_distance`` (0.14 m: robot radius 0.09 + ball
        radius 0.0215 + 0.03 for vision noise, i.e. the ball is at the robot's front), the ball
        is on the ground (centre below ``max_control_height``, 0.05 m) and moves relative to
        that robot slower than ``max_relative_speed`` (1.0 m/s: a pass rolling past is not
        controlled); when both teams are that close, only the one nearer by more than
        ``contest_margin`` (0.03 m) claims it (a 50/50 duel is nobody's new ball).
    A team *holds* the ball while its nearest robot is within ``lose_distance`` (0.30 m, a
    robot's width of give so a dribble's small bounces do not count as losing it) and the ball
    does not move away from that robot faster than ``kicked_speed`` (2.0 m/s: it was kicked).
    Transitions:
      - loose -> ours/theirs: that team has claimed for ``gain_time`` (0.05 s, 3 frames at 60 Hz).
      - ours -> theirs (and back): the other team has claimed for ``gain_time`` while the holder
        does not claim (in a duel the holder keeps the ball until the other side clearly has it).
      - ours/theirs -> loose: the holder has not held it for ``lose_time`` (0.10 s).
    our_ball / their_ball / loose_ball: the tracker's state is ours / theirs / loose (exactly one
    holds).

offense / defense
    offense: our_ball, or loose_ball and we reach the ball first: each robot's intercept time is
    the earliest sampled time tau (0..3 s every 0.05 s) with ``reach(ball(tau)) <= tau`` (the
    ball predicted by perception's trajectory, else the flat two-phase model from its velocity;
    ``reach`` is a trapezoidal run at 2.0 m/s and 3.0 m/s^2 from rest to within 0.11 m of the
    ball, the same capability the tactics' time estimates assume). We are first when our best
    time beats theirs by more than ``race_margin`` (0.10 s); they are when theirs beats ours by
    as much; inside the margin the previous answer stands (no flicker on a tie; a ball that
    just left our robot stays offense until they are clearly first). Goalies race
    too. With no robots of ours: defense; with none of theirs (and some of ours): offense.
    defense: not offense.

Ball regions (ball centre, x/y in m; a non-finite ball makes every region false)
    their_side: x > 0. our_side: x < 0 (a ball exactly on the halfway line is on neither).
    midfield: |x| < half_length / 3 (``midfield_fraction``; the middle third of the field).
    in_our_corner: x < -half_length + field_length / 4 (``corner_depth_fraction``: the quarter of
    the field at our goal line; a ball over the goal line counts) and |y| > goal_width / 2 +
    ``corner_margin`` (0.5 m: wide of the goal mouth, where a direct shot has little angle and
    corner plays cross or clear). in_their_corner: the same at x > half_length - field_length/4.
    ball_x_gt{x}: x > x. ball_x_lt{x}: x < x. ball_absy_gt{y}: |y| > y. ball_absy_lt{y}: |y| < y.
    near_their_goal{d}: the ball within d m of their goal centre (a shot from farther than
    about 2 m is saved by a good goalie).
    shot_open{deg}: from the ball, the widest gap on their goal that no opponent can close
    before the shot arrives is at least deg degrees (`skills.kicking.shot_window`: opponents
    grow by how far they get while the ball flies; our robot nearest the ball is the shooter
    and does not block). A wall of defenders in front of their goal closes it.

Counts
    n_opponents_our_side{n}: at least n opponents other than their goalie
    (`opponent_roles.their_goalie_id`) have x < 0.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

from smallsize.evaluation.opponent_roles import their_goalie_id
from smallsize.perception.trajectory import BallTrajectory
from smallsize.skills.kicking import shot_window
from smallsize.strategy.defaults import GAME_STATE_PREDICATES, default_predicate_registry
from smallsize.strategy.game_states import game_state_name
from smallsize.strategy.registry import Evaluator, PredicateRegistry
from smallsize.world.game_state import GameState
from smallsize.world.state import RobotState, WorldState

__all__ = [
    "Possession",
    "PossessionParams",
    "PossessionReading",
    "PossessionTracker",
    "PredicateParams",
    "RegionParams",
    "WorldPredicates",
    "game_state_predicate",
    "intercept_times",
]

log = logging.getLogger(__name__)

_EPS_T = 1e-6  # s; frame times are sums of floats, 3 x (1/60) must count as 0.05 s


class Possession(StrEnum):
    OURS = "ours"
    THEIRS = "theirs"
    LOOSE = "loose"


@dataclass(frozen=True)
class PossessionParams:
    """Possession and ball-race thresholds (see the module docstring for how they combine)."""

    # m, robot centre to ball centre: 0.09 radius + 0.0215 ball + 0.03 noise (ball at the front)
    gain_distance: float = 0.14
    # m; beyond this from every robot of the holder the ball has left them (a robot's width)
    lose_distance: float = 0.30
    # s a claim must last before possession changes (3 frames at 60 Hz)
    gain_time: float = 0.05
    # s the holder must be off the ball before it is loose (6 frames at 60 Hz)
    lose_time: float = 0.10
    # m/s; a ball passing a robot faster than this is not under its control
    max_relative_speed: float = 1.0
    # m/s; a ball leaving the holder faster than this was kicked (holding ends at once)
    kicked_speed: float = 2.0
    # m, ball centre height; above it (a chip in flight) nobody controls the ball
    max_control_height: float = 0.05
    # m; both teams at the ball: the one nearer by more than this claims it, else nobody does
    contest_margin: float = 0.03
    # s; a loose ball's race must be won by this much to flip offense/defense (no flicker on ties)
    race_margin: float = 0.40
    # m/s and m/s^2; the robots' capability in the race (tactics.base uses the same figures)
    robot_speed: float = 2.0
    robot_accel: float = 3.0
    # m; a robot reaches the ball when its centre is this close (robot radius + ball radius)
    reach_radius: float = 0.11
    # s; how far ahead the ball is sampled in the race, and how finely
    race_horizon: float = 3.0
    race_dt: float = 0.05


@dataclass(frozen=True)
class RegionParams:
    """Field-region definitions, relative to the field's dimensions."""

    # midfield: |x| below this share of the half length (the middle third of the field)
    midfield_fraction: float = 1.0 / 3.0
    # corners: within this share of the field length from the goal line
    corner_depth_fraction: float = 0.25
    # m; corners start this far wide of the goal posts (little direct-shot angle out there)
    corner_margin: float = 0.5


@dataclass(frozen=True)
class PredicateParams:
    possession: PossessionParams = field(default_factory=PossessionParams)
    regions: RegionParams = field(default_factory=RegionParams)


def game_state_predicate(game: GameState) -> str:
    """The one `GAME_STATE_PREDICATES` name that holds for ``game``."""
    return game_state_name(game.phase.value, game.ours)


def _finite_robots(robots: tuple[RobotState, ...]) -> tuple[RobotState, ...]:
    return tuple(r for r in robots if math.isfinite(r.pos[0]) and math.isfinite(r.pos[1]))


def _reach_time(dist: np.ndarray, speed: float, accel: float) -> np.ndarray:
    """Trapezoidal run from rest over ``dist`` (accelerate, cruise, brake), vectorized."""
    d = np.maximum(dist, 0.0)
    ramp = speed * speed / accel  # distance needed to reach full speed and brake again
    return np.where(d < ramp, 2.0 * np.sqrt(d / accel), d / speed + speed / accel)


def _ball_samples(world: WorldState, taus: np.ndarray) -> np.ndarray:
    """(k, 2) predicted ball positions at world.t + taus."""
    traj = world.ball_trajectory
    if traj is not None and hasattr(traj, "position"):
        try:
            pts = np.asarray(traj.position(world.t + taus), float)[:, :2]
            if np.all(np.isfinite(pts)):
                return pts
        except Exception as e:  # noqa: BLE001 - fall back to our own model, never crash
            log.debug("ball trajectory failed (%s); using the flat model", e)
    ball = world.ball
    traj = BallTrajectory.flat(
        world.t,
        ball.pos[:2],
        ball.vel[:2],
        world.field.ball_model,
        ball_radius=world.field.ball_radius,
    )
    return np.asarray(traj.position(world.t + taus), float)[:, :2]


def intercept_times(
    world: WorldState,
    robots: tuple[RobotState, ...],
    params: PossessionParams | None = None,
    ball_samples: np.ndarray | None = None,
) -> np.ndarray:
    """Each robot's earliest time to the (moving) ball, s (the ball race of `offense`)."""
    p = params if params is not None else PossessionParams()
    if not robots:
        return np.zeros(0)
    taus = np.arange(0.0, p.race_horizon + 0.5 * p.race_dt, p.race_dt)
    pts = _ball_samples(world, taus) if ball_samples is None else ball_samples
    pos = np.array([r.pos[:2] for r in robots], float)
    d = np.linalg.norm(pos[:, None, :] - pts[None, :, :], axis=-1) - p.reach_radius
    reach = _reach_time(d, p.robot_speed, p.robot_accel)
    return np.min(np.maximum(reach, taus[None, :]), axis=1)


@dataclass(frozen=True)
class PossessionReading:
    """The tracker's answer for one frame."""

    state: Possession
    offense: bool
    debug: dict[str, Any]


class PossessionTracker:
    """Who has the ball, with hysteresis (module docstring). One per team, updated per frame."""

    def __init__(self, params: PossessionParams | None = None) -> None:
        self.params = params if params is not None else PossessionParams()
        self.reset()

    def reset(self) -> None:
        self.state = Possession.LOOSE
        self.offense = False
        self._claim_since: dict[bool, float | None] = {True: None, False: None}
        self._off_since: float | None = None  # when the holder stopped holding
        self._decided = False  # offense has been answered since the reset

    def _nearest(self, world: WorldState, ours: bool) -> tuple[RobotState | None, float]:
        robots = _finite_robots(world.ours if ours else world.theirs)
        if not robots:
            return None, math.inf
        b = world.ball.pos[:2]
        d = [float(np.hypot(*(r.pos[:2] - b))) for r in robots]
        i = int(np.argmin(d))
        return robots[i], d[i]

    def update(self, world: WorldState) -> PossessionReading:
        p = self.params
        t = world.t
        ball = world.ball
        bpos = np.asarray(ball.pos, float)
        bvel = np.asarray(ball.vel, float)
        if not (np.all(np.isfinite(bpos[:2])) and np.all(np.isfinite(bvel[:2]))):
            dbg = {"state": self.state.value, "offense": self.offense, "why": "ball not finite"}
            return PossessionReading(self.state, self.offense, dbg)
        low = float(bpos[2]) <= p.max_control_height if len(bpos) > 2 else True
        near: dict[bool, tuple[RobotState | None, float]] = {
            side: self._nearest(world, side) for side in (True, False)
        }
        claim = {True: False, False: False}
        hold = {True: False, False: False}
        info: dict[bool, dict[str, Any]] = {}
        for side in (True, False):
            robot, d = near[side]
            rel = math.inf
            away = 0.0
            if robot is not None:
                dv = bvel[:2] - np.asarray(robot.vel, float)[:2]
                rel = float(np.hypot(*dv))
                off = bpos[:2] - robot.pos[:2]
                n = float(np.hypot(*off))
                away = float(dv @ off / n) if n > 1e-9 else 0.0
            claim[side] = bool(low and d < p.gain_distance and rel < p.max_relative_speed)
            hold[side] = bool(low and d < p.lose_distance and away < p.kicked_speed)
            info[side] = {
                "robot": None if robot is None else robot.robot_id,
                "dist": round(d, 3) if math.isfinite(d) else None,
                "rel_speed": round(rel, 3) if math.isfinite(rel) else None,
            }
        if claim[True] and claim[False]:
            diff = near[False][1] - near[True][1]  # > 0: we are nearer
            claim = {True: diff > p.contest_margin, False: -diff > p.contest_margin}
        carrier = ball.carrier
        instant = {True: False, False: False}
        if carrier is not None:
            side = bool(carrier[0])
            claim = {side: True, not side: False}
            hold[side] = True
            instant[side] = True
        for side in (True, False):
            if claim[side]:
                if self._claim_since[side] is None:
                    self._claim_since[side] = t
            else:
                self._claim_since[side] = None

        def claimed(side: bool) -> bool:
            since = self._claim_since[side]
            return instant[side] or (since is not None and t - since >= p.gain_time - _EPS_T)

        why = "no change"
        prev = self.state
        if prev is Possession.LOOSE:
            self._off_since = None
            if claimed(True) and not claimed(False):
                self.state, why = Possession.OURS, "we claimed the ball"
            elif claimed(False) and not claimed(True):
                self.state, why = Possession.THEIRS, "they claimed the ball"
        else:
            holder = prev is Possession.OURS
            if claimed(not holder) and not claim[holder]:
                self.state = Possession.THEIRS if holder else Possession.OURS
                why = "the other team took the ball"
                self._off_since = None
            elif hold[holder]:
                self._off_since = None
            else:
                if self._off_since is None:
                    self._off_since = t
                if t - self._off_since >= p.lose_time - _EPS_T:
                    self.state, why = Possession.LOOSE, "the holder lost the ball"
                    self._off_since = None

        race: dict[str, Any] = {}
        if self.state is Possession.OURS:
            self.offense = True
        elif self.state is Possession.THEIRS:
            self.offense = False
        else:
            self.offense, race = self._race(world)
        self._decided = True
        debug = {
            "state": self.state.value,
            "offense": self.offense,
            "why": why,
            "ours": {**info[True], "claim": claim[True], "hold": hold[True]},
            "theirs": {**info[False], "claim": claim[False], "hold": hold[False]},
            "carrier": None if carrier is None else [bool(carrier[0]), int(carrier[1])],
        }
        if race:
            debug["race"] = race
        return PossessionReading(self.state, self.offense, debug)

    def _race(self, world: WorldState) -> tuple[bool, dict[str, Any]]:
        p = self.params
        ours, theirs = _finite_robots(world.ours), _finite_robots(world.theirs)
        if not ours:
            return False, {"why": "no robots of ours"}
        if not theirs:
            return True, {"why": "no opponents"}
        taus = np.arange(0.0, p.race_horizon + 0.5 * p.race_dt, p.race_dt)
        pts = _ball_samples(world, taus)
        t_us = intercept_times(world, ours, p, pts)
        t_them = intercept_times(world, theirs, p, pts)
        i, j = int(np.argmin(t_us)), int(np.argmin(t_them))
        lead = float(t_them[j] - t_us[i])  # > 0: we are there first
        if lead > p.race_margin:
            offense = True
        elif lead < -p.race_margin:
            offense = False
        elif self._decided:
            offense = self.offense  # inside the margin: the previous answer (possession's too)
        else:
            offense = lead >= 0.0  # first look after a reset: the raw winner
        return offense, {
            "ours": [ours[i].robot_id, round(float(t_us[i]), 3)],
            "theirs": [theirs[j].robot_id, round(float(t_them[j]), 3)],
            "lead": round(lead, 3),
        }


def _finite(*v: float) -> bool:
    return all(math.isfinite(x) for x in v)


class WorldPredicates:
    """The world predicates of one team (module docstring); ``update`` once per frame."""

    def __init__(
        self,
        registry: PredicateRegistry | None = None,
        params: PredicateParams | None = None,
        tracker: PossessionTracker | None = None,
        extra: Mapping[str, Callable[..., bool]] | None = None,
    ) -> None:
        """``extra``: implementations for predicates a caller added to ``registry``."""
        self.registry = registry if registry is not None else default_predicate_registry()
        self.params = params if params is not None else PredicateParams()
        self.tracker = tracker if tracker is not None else PossessionTracker(self.params.possession)
        self.world: WorldState | None = None
        self.game: GameState | None = None
        self.game_state = "stop"
        self.possession = Possession.LOOSE
        self.offense = False
        self.their_goalie: int | None = None
        self.n_opponents_on_our_side = 0
        self._ball = (math.nan, math.nan)
        self._ball_ok = False
        self._regions: dict[str, bool] = {}
        self._possession_debug: dict[str, Any] = {}
        impls = {**self._implementations(), **dict(extra or {})}
        impls = {k: v for k, v in impls.items() if k in self.registry}
        self._evaluate = self.registry.bind(impls)

    # The per-frame step ---------------------------------------------------------------------

    def update(self, world: WorldState, game: GameState) -> None:
        self.world, self.game = world, game
        self.game_state = game_state_predicate(game)
        reading = self.tracker.update(world)
        self.possession, self.offense = reading.state, reading.offense
        self._possession_debug = reading.debug
        x, y = float(world.ball.pos[0]), float(world.ball.pos[1])
        self._ball = (x, y)
        f, r = world.field, self.params.regions
        ok = self._ball_ok = _finite(x, y)
        corner_x = f.half_length - r.corner_depth_fraction * f.field_length
        wide = abs(y) > f.goal_width / 2.0 + r.corner_margin
        self._regions = {
            "their_side": ok and x > 0.0,
            "our_side": ok and x < 0.0,
            "midfield": ok and abs(x) < r.midfield_fraction * f.half_length,
            "in_our_corner": ok and x < -corner_x and wide,
            "in_their_corner": ok and x > corner_x and wide,
        }
        self.their_goalie = their_goalie_id(world, game)
        self._shot_width: float | None = None  # computed when a play asks (shot_open)
        self.n_opponents_on_our_side = sum(
            1
            for o in world.theirs
            if o.robot_id != self.their_goalie and math.isfinite(o.pos[0]) and o.pos[0] < 0.0
        )

    def evaluator(self) -> Evaluator:
        """``evaluate(name, args) -> bool`` over the latest ``update`` (for `PlaySelector`)."""
        return self._evaluate

    def holds(self, name: str, *args: float) -> bool:
        return self._evaluate(name, tuple(float(a) for a in args))

    # Implementations -----------------------------------------------------------------------

    def _shot_window(self) -> float:
        """The ball's shot window this frame (rad), from our robot nearest the ball."""
        if self._shot_width is None:
            world = self.world
            ball = np.array(self._ball)
            shooter = min(
                (r for r in world.ours if np.all(np.isfinite(r.pos))),
                key=lambda r: float(np.hypot(*(r.pos - ball))),
                default=None,
            )
            self._shot_width = shot_window(
                world, ball, exclude_id=None if shooter is None else shooter.robot_id
            )
        return self._shot_width

    def _need(self) -> None:
        if self.world is None:
            raise RuntimeError("WorldPredicates.update(world, game) was not called yet")

    def _implementations(self) -> dict[str, Callable[..., bool]]:
        impls: dict[str, Callable[..., bool]] = {}

        def state_is(name: str) -> Callable[[], bool]:
            def fn() -> bool:
                self._need()
                return self.game_state == name

            return fn

        for name in GAME_STATE_PREDICATES:
            impls[name] = state_is(name)

        def possession_is(which: Possession) -> Callable[[], bool]:
            def fn() -> bool:
                self._need()
                return self.possession is which

            return fn

        impls["our_ball"] = possession_is(Possession.OURS)
        impls["their_ball"] = possession_is(Possession.THEIRS)
        impls["loose_ball"] = possession_is(Possession.LOOSE)

        def offense() -> bool:
            self._need()
            return self.offense

        def defense() -> bool:
            self._need()
            return not self.offense

        impls["offense"] = offense
        impls["defense"] = defense

        def region(name: str) -> Callable[[], bool]:
            def fn() -> bool:
                self._need()
                return self._regions[name]

            return fn

        for name in ("their_side", "our_side", "midfield", "in_our_corner", "in_their_corner"):
            impls[name] = region(name)

        def ball_x_gt(x: float) -> bool:
            self._need()
            return self._ball_ok and self._ball[0] > x

        def ball_x_lt(x: float) -> bool:
            self._need()
            return self._ball_ok and self._ball[0] < x

        def ball_absy_gt(y: float) -> bool:
            self._need()
            return self._ball_ok and abs(self._ball[1]) > y

        def ball_absy_lt(y: float) -> bool:
            self._need()
            return self._ball_ok and abs(self._ball[1]) < y

        def near_their_goal(d: float) -> bool:
            self._need()
            if not self._ball_ok:
                return False
            goal = self.world.field.their_goal_center
            return math.hypot(self._ball[0] - goal[0], self._ball[1] - goal[1]) < d

        def shot_open(deg: float) -> bool:
            self._need()
            if not self._ball_ok:
                return False
            return self._shot_window() >= math.radians(deg)

        def n_opponents_our_side(n: float) -> bool:
            self._need()
            return self.n_opponents_on_our_side >= n

        impls.update(
            ball_x_gt=ball_x_gt,
            ball_x_lt=ball_x_lt,
            ball_absy_gt=ball_absy_gt,
            ball_absy_lt=ball_absy_lt,
            near_their_goal=near_their_goal,
            shot_open=shot_open,
            n_opponents_our_side=n_opponents_our_side,
        )
        return impls

    # For the viewer ------------------------------------------------------------------------

    def debug(self) -> dict[str, Any]:
        """The latest frame's facts: game state, possession (with why), regions, counts."""
        if self.world is None:
            return {"updated": False}
        x, y = self._ball
        return {
            "t": self.world.t,
            "game_state": self.game_state,
            "possession": self.possession.value,
            "offense": self.offense,
            "possession_detail": self._possession_debug,
            "ball": [round(x, 3), round(y, 3)] if _finite(x, y) else None,
            "regions": dict(self._regions),
            "their_goalie": self.their_goalie,
            "n_opponents_our_side": self.n_opponents_on_our_side,
        }
