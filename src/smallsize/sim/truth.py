"""The simulator's exact state after a vision frame, for tests, benchmarks and the auto-referee.

Coordinates are the simulator's world frame, which is the vision frame (not team-normalized):
metres, radians, seconds. Teams are the `Team` enum values of ssl_gc_common.proto
(YELLOW = 1, BLUE = 2).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from enum import Enum

import numpy as np

YELLOW = 1
BLUE = 2


class TouchKind(Enum):
    CONTACT = "contact"  # the ball touched the robot's body or front face
    DRIBBLE = "dribble"  # the ball is held by a spinning dribbler
    KICK = "kick"  # the flat kicker fired on the ball
    CHIP = "chip"  # the chip kicker fired on the ball


@dataclass(frozen=True)
class BallTouch:
    """A robot touching the ball during the last frame."""

    team: int
    robot_id: int
    kind: TouchKind
    t: float
    # Ball speed right after a kick or chip (m/s, 3D); 0 for plain contacts.
    speed: float = 0.0


@dataclass(frozen=True)
class RobotCrash:
    """Two robots touching during the last frame; speeds are the robots' speeds before contact."""

    index_a: int
    index_b: int
    # Relative velocity projected on the line between the centres (m/s, >= 0 when closing).
    closing_speed: float
    speed_a: float
    speed_b: float
    location: tuple[float, float]


@dataclass(frozen=True)
class SimTruth:
    """Exact state after a frame. Robot arrays are indexed alike, one row per robot slot."""

    t: float
    frame: int
    ball_pos: np.ndarray  # (3,) x, y, z of the ball centre
    ball_vel: np.ndarray  # (3,)
    robot_team: np.ndarray  # (N,) int: YELLOW or BLUE
    robot_id: np.ndarray  # (N,) int
    robot_present: np.ndarray  # (N,) bool: on the field
    robot_pos: np.ndarray  # (N, 2)
    robot_heading: np.ndarray  # (N,)
    robot_vel: np.ndarray  # (N, 2) world frame
    robot_omega: np.ndarray  # (N,)
    robot_dribbling: np.ndarray  # (N,) bool: ball held by this robot's dribbler
    touches: tuple[BallTouch, ...] = field(default_factory=tuple)
    crashes: tuple[RobotCrash, ...] = field(default_factory=tuple)

    def robot_index(self, team: int, robot_id: int) -> int:
        """Row of (team, id); raises KeyError when that robot does not exist."""
        rows = np.flatnonzero((self.robot_team == team) & (self.robot_id == robot_id))
        if rows.size == 0:
            raise KeyError((team, robot_id))
        return int(rows[0])

    def team_rows(self, team: int) -> np.ndarray:
        return np.flatnonzero((self.robot_team == team) & self.robot_present)


_new_object = object.__new__


def frozen_record(cls, *values):
    """cls(*values) for a frozen dataclass of plain fields (no __post_init__, no slots), built
    without the generated __init__, which sets each field through object.__setattr__: several
    times cheaper for the records made every frame (SimTruth, StepResult, RefereeUpdate). The
    values are every field's, in declaration order; the object is the one __init__ makes."""
    names = _field_names(cls)
    if len(values) != len(names):
        raise TypeError(f"{cls.__name__} takes {len(names)} values, got {len(values)}")
    obj = _new_object(cls)
    obj.__dict__.update(zip(names, values, strict=False))  # lengths checked above
    return obj


_FIELD_NAMES: dict[type, tuple[str, ...]] = {}


def _field_names(cls) -> tuple[str, ...]:
    names = _FIELD_NAMES.get(cls)
    if names is None:
        if "__slots__" in cls.__dict__ or hasattr(cls, "__post_init__"):
            raise TypeError(f"{cls.__name__} is not a plain dataclass")
        names = _FIELD_NAMES[cls] = tuple(f.name for f in fields(cls))
    return names
