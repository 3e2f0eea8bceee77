"""WorldState: the frozen, team-normalized picture of the world that every decision layer reads.

Team-normalized: SI units, our goal at -x, we attack +x, whatever colour we play and whichever
side the referee gives us. Perception does the one conversion from the vision frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from smallsize.geom import FieldGeometry


@dataclass(frozen=True)
class RobotState:
    """One tracked robot (ours or theirs)."""

    robot_id: int
    pos: np.ndarray  # (2,) m
    heading: float  # rad, (-pi, pi]
    vel: np.ndarray  # (2,) m/s
    omega: float  # rad/s
    visible: bool = True  # seen by a camera recently (False while coasting)
    last_seen: float = 0.0  # s, time of the last detection


@dataclass(frozen=True)
class BallState:
    """The tracked ball."""

    pos: np.ndarray  # (3,) m; z > radius when in the air
    vel: np.ndarray  # (3,) m/s
    visible: bool = True
    chipped: bool = False  # in a chip's flight or hops
    last_seen: float = 0.0
    # (ours, robot_id) of the robot holding the ball in its dribbler, None when nobody does.
    carrier: tuple[bool, int] | None = None
    visibility: float = 1.0  # 0..1, share of recent frames in which the ball was seen


@dataclass(frozen=True)
class WorldState:
    """Everything the team knows at time t. Produced by perception once per vision frame."""

    t: float
    field: FieldGeometry
    ball: BallState
    ours: tuple[RobotState, ...]
    theirs: tuple[RobotState, ...]
    # Answers "where is the ball at time t" (perception.ball_trajectory); None without a ball.
    ball_trajectory: Any = None
    # Whatever perception wants the viewer and the log to show (not read by decisions).
    debug: dict = field(default_factory=dict)
    # Capture time (s, vision clock) of the newest camera frame behind this state; t is later
    # by the latency perception predicted over (vision + radio).
    t_capture: float = 0.0
    frame_number: int = 0  # vision frames perception has assembled so far
    # The latest detected kick while its ball is still moving (perception.KickEvent), else None.
    kick: Any = None

    def our_robot(self, robot_id: int) -> RobotState | None:
        return next((r for r in self.ours if r.robot_id == robot_id), None)

    def their_robot(self, robot_id: int) -> RobotState | None:
        return next((r for r in self.theirs if r.robot_id == robot_id), None)

    def positions(self, ours: bool) -> np.ndarray:
        """(n, 2) positions of one team's robots (empty (0, 2) when none)."""
        robots = self.ours if ours else self.theirs
        if not robots:
            return np.zeros((0, 2))
        return np.array([r.pos for r in robots])

    def velocities(self, ours: bool) -> np.ndarray:
        robots = self.ours if ours else self.theirs
        if not robots:
            return np.zeros((0, 2))
        return np.array([r.vel for r in robots])
