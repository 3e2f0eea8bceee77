"""What every tactic is: a per-robot object that turns the world into an Intent each frame.

A role is a tactic with its parameters fixed (from a play file line) assigned to a robot. The
tactic object owns that role's memory (its skill state machines) for as long as the play runs.
Each frame the team calls `step(ctx, robot)` for the robot holding the role; the returned
`Intent` is a navigation target plus what the kicker and dribbler should do. `status` tells the
play how the tactic is doing (the active role's status advances or aborts the play).
`estimated_time(ctx, robot)` is what role assignment minimises.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from smallsize.strategy.selection import TacticStatus as Status
from smallsize.world.game_state import GameState
from smallsize.world.state import RobotState, WorldState


@dataclass(frozen=True)
class Intent:
    """One robot's wish for the next frame (team-normalized frame, SI)."""

    pos: tuple[float, float]
    heading: float | None = None
    avoid_ball: bool = False
    max_speed: float | None = None
    allow_own_defense_area: bool = False
    allow_their_defense_area: bool = False
    allow_outside_field: bool = False  # past the field lines, up to the wall (ball placement)
    kick_speed: float = 0.0  # m/s; > 0 arms the kicker for this frame
    kick_angle_deg: float = 0.0  # > 0 chips
    dribbler_rpm: float = 0.0
    priority: int = 0  # safety-search order: the ball handler goes first
    label: str = ""  # what the robot is doing, for the viewer

    def __post_init__(self) -> None:
        p = self.pos
        # Fast path: already two Python floats (what most tactics pass); else through NumPy.
        if not (type(p) is tuple and len(p) == 2 and type(p[0]) is float and type(p[1]) is float):
            p = tuple(float(v) for v in np.asarray(p, dtype=float).reshape(-1))
        if len(p) != 2 or not all(math.isfinite(v) for v in p):
            raise ValueError(f"Intent position must be 2 finite numbers, got {self.pos!r}")
        object.__setattr__(self, "pos", p)


@dataclass
class TacticContext:
    """Everything a tactic may read in one frame. Built once per frame by the team."""

    world: WorldState
    game: GameState
    t: float
    # role number -> our robot id holding it, for this play (pass 2 finds its receiver here)
    role_robots: dict[int, int] = field(default_factory=dict)
    # opponent role number -> their robot id (OROLE selectors)
    orole_robots: dict[int, int] = field(default_factory=dict)
    # shared per-frame caches and the passer/receiver signals, filled by the team
    shared: dict[str, Any] = field(default_factory=dict)
    goalie_id: int | None = None
    rng: np.random.Generator | None = None

    @property
    def field(self):
        return self.world.field


# Rough robot capability for time estimates (role assignment only, not for control).
EST_SPEED = 2.0  # m/s
EST_ACCEL = 3.0  # m/s^2
EST_TURN_RATE = 4.0  # rad/s


def travel_time(robot: RobotState, target, heading: float | None = None) -> float:
    """Time for a trapezoidal run from the robot to target (and a turn to heading)."""
    d = float(np.hypot(*(np.asarray(target, float) - robot.pos)))
    ramp = EST_SPEED**2 / EST_ACCEL  # distance to speed up and brake
    t = 2 * math.sqrt(d / EST_ACCEL) if d < ramp else d / EST_SPEED + EST_SPEED / EST_ACCEL
    if heading is not None:
        turn = abs(math.remainder(heading - robot.heading, 2 * math.pi)) / EST_TURN_RATE
        t = max(t, turn)
    return t


class Tactic(ABC):
    """Base of all tactics. Subclasses set `name`, and `is_active` if they handle the ball."""

    name: ClassVar[str] = "tactic"
    is_active: ClassVar[bool] = False

    def __init__(self) -> None:
        self._status = Status.IN_PROGRESS
        self.debug: dict[str, Any] = {}

    @property
    def status(self) -> Status:
        return self._status

    @abstractmethod
    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        """The robot's intent for the next frame; may update `status` and `debug`."""

    @abstractmethod
    def target(self, ctx: TacticContext) -> np.ndarray:
        """Where this role wants its robot (used to estimate who should take it)."""

    def estimated_time(self, ctx: TacticContext, robot: RobotState) -> float:
        return travel_time(robot, self.target(ctx))

    def describe(self) -> str:
        return self.name


__all__ = ["Intent", "Status", "Tactic", "TacticContext", "travel_time"]
