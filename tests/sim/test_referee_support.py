"""Synthetic-truth helper shared by the referee and foul tests (no tests here).

`World` holds a ball and a few robots, builds a `SimTruth` per frame and feeds the referee; it
moves the ball and robots by their velocities and applies the referee's ball teleports, like the
simulator does.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.proto import ssl_gc_game_event_pb2 as ge_pb2
from smallsize.proto import ssl_gc_referee_message_pb2 as ref_pb2
from smallsize.sim.referee import AutoReferee, RefereeConfig, RefereeUpdate
from smallsize.sim.truth import BLUE, YELLOW, BallTouch, RobotCrash, SimTruth, TouchKind

Ref = ref_pb2.Referee
GameEvent = ge_pb2.GameEvent
R = 0.0215
DT = 1.0 / 60.0

__all__ = [
    "BLUE",
    "DT",
    "R",
    "YELLOW",
    "BallTouch",
    "GameEvent",
    "Ref",
    "RobotCrash",
    "TouchKind",
    "World",
    "playing_world",
    "standard_world",
]


@dataclass
class Bot:
    team: int
    rid: int
    pos: np.ndarray
    vel: np.ndarray = field(default_factory=lambda: np.zeros(2))
    dribbling: bool = False
    present: bool = True


class World:
    def __init__(self, division: str = "A", **cfg) -> None:
        self.field = FieldGeometry.division_a() if division == "A" else FieldGeometry.division_b()
        cfg.setdefault("fouls", True)
        self.config = RefereeConfig(division=division, **cfg)
        self.ref = AutoReferee(self.field, self.config, np.random.default_rng(1))
        self.t = 0.0
        self.frame = 0
        self.ball = np.array([0.0, 0.0, R])
        self.ball_vel = np.zeros(3)
        self.bots: list[Bot] = []
        self.updates: list[RefereeUpdate] = []
        self.events: list = []
        self.teleports: list[tuple[float, float]] = []
        self.last: RefereeUpdate | None = None
        self.touch_next: list[BallTouch] = []

    # --- scene --------------------------------------------------------------------------------
    def add(self, team: int, rid: int, x: float, y: float) -> Bot:
        b = Bot(team, rid, np.array([x, y], float))
        self.bots.append(b)
        return b

    def bot(self, team: int, rid: int) -> Bot:
        return next(b for b in self.bots if b.team == team and b.rid == rid)

    def index(self, team: int, rid: int) -> int:
        return next(i for i, b in enumerate(self.bots) if b.team == team and b.rid == rid)

    def place_ball(self, x: float, y: float, z: float = R, vel=(0.0, 0.0, 0.0)) -> None:
        self.ball = np.array([x, y, z], float)
        self.ball_vel = np.array(vel, float)

    def truth(self, touches=(), crashes=()) -> SimTruth:
        n = len(self.bots)
        return SimTruth(
            t=self.t,
            frame=self.frame,
            ball_pos=self.ball.copy(),
            ball_vel=self.ball_vel.copy(),
            robot_team=np.array([b.team for b in self.bots], int),
            robot_id=np.array([b.rid for b in self.bots], int),
            robot_present=np.array([b.present for b in self.bots], bool),
            robot_pos=np.array([b.pos for b in self.bots], float).reshape(n, 2),
            robot_heading=np.zeros(n),
            robot_vel=np.array([b.vel for b in self.bots], float).reshape(n, 2),
            robot_omega=np.zeros(n),
            robot_dribbling=np.array([b.dribbling for b in self.bots], bool),
            touches=tuple(touches),
            crashes=tuple(crashes),
        )

    # --- time ---------------------------------------------------------------------------------
    def touch(self, team: int, rid: int, kind: TouchKind = TouchKind.CONTACT, speed: float = 0.0):
        return BallTouch(team, rid, kind, self.t + DT, speed)

    def step(self, touches=(), crashes=()) -> RefereeUpdate:
        self.t += DT
        self.frame += 1
        self.ball = self.ball + self.ball_vel * DT
        if self.ball[2] < R:
            self.ball[2] = R
        for b in self.bots:
            b.pos = b.pos + b.vel * DT
        upd = self.ref.update(self.truth(touches, crashes))
        assert self.ref.internal_errors == 0, "the referee hit an internal error"
        msg = upd.message
        assert msg.IsInitialized(), "a required Referee field is missing"
        msg.SerializeToString()
        if upd.ball_teleport is not None:
            self.ball = np.array([*upd.ball_teleport, R])
            self.ball_vel = np.zeros(3)
            self.teleports.append(upd.ball_teleport)
        self.updates.append(upd)
        self.events.extend(upd.new_events)
        self.last = upd
        return upd

    def run(self, seconds: float, **kw) -> RefereeUpdate:
        upd = self.last
        for _ in range(max(int(round(seconds / DT)), 1)):
            upd = self.step(**kw)
        return upd

    def run_until(self, cond, seconds: float = 30.0) -> RefereeUpdate:
        for _ in range(int(seconds / DT)):
            upd = self.step()
            if cond(upd):
                return upd
        raise AssertionError(f"condition not met within {seconds} s; command {self.command}")

    def until_command(self, command: int, seconds: float = 30.0) -> RefereeUpdate:
        return self.run_until(lambda u: u.message.command == command, seconds)

    # --- views --------------------------------------------------------------------------------
    @property
    def msg(self):
        return self.last.message

    @property
    def command(self) -> int:
        return self.last.message.command if self.last else -1

    def event_types(self) -> list[int]:
        return [e.type for e in self.events]

    def events_of(self, kind: int) -> list:
        return [e for e in self.events if e.type == kind]

    def start_game(self, seconds: float = 30.0) -> RefereeUpdate:
        """Run the kick-off sequence until NORMAL_START."""
        return self.until_command(Ref.NORMAL_START, seconds)

    def kick(self, team: int, rid: int, vel, kind: TouchKind = TouchKind.KICK) -> RefereeUpdate:
        """One frame in which (team, rid) kicks the ball with velocity vel (3D)."""
        self.ball_vel = np.array(vel, float)
        speed = float(np.linalg.norm(self.ball_vel))
        return self.step(touches=[self.touch(team, rid, kind, speed)])


def standard_world(division: str = "A", **cfg) -> World:
    """Three robots a side in their own halves (blue defends the goal at +x iff
    blue_team_on_positive_half), all >= 0.5 m from the centre: id 0 is the keeper.

    The HALT and kick-off preparation are shortened (tests of those times use the config)."""
    cfg.setdefault("halt_time_s", 0.2)
    cfg.setdefault("kickoff_prepare_s", 1.0)
    w = World(division, **cfg)
    blue_sign = 1.0 if w.config.blue_team_on_positive_half else -1.0
    half = w.field.half_length
    for team, sign in ((BLUE, blue_sign), (YELLOW, -blue_sign)):
        w.add(team, 0, sign * (half - 0.3), 0.0)  # keeper, in its own defense area
        w.add(team, 1, sign * 0.7, 0.0 if team == w.config.first_kickoff_team else 2.0)
        w.add(team, 2, sign * 2.0, -2.0)
    return w


def playing_world(division: str = "A", **cfg) -> World:
    """standard_world after the kick-off: the ball was kicked and rolls (in play)."""
    w = standard_world(division, **cfg)
    w.start_game()
    team = w.config.first_kickoff_team
    w.bot(team, 1).pos[:] = (w.ref.own_goal_sign(team) * 0.11, 0.0)
    w.kick(team, 1, (0.0, 1.0, 0.0))
    w.bot(team, 1).pos[:] = (w.ref.own_goal_sign(team) * 0.7, 0.0)
    w.run(0.2)
    w.ball_vel[:] = 0.0
    return w
