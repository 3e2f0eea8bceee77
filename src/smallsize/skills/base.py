"""What every skill is: an explicit state machine with named states and a transition table.

A skill is the per-robot memory of one low-level behaviour (get behind the ball, intercept, aim
and kick, ...). Tactics own their skills and call `step(...)` once per frame; the skill returns an
`Intent` (navigation target plus kicker and dribbler).

Every skill declares its states (a `StrEnum`), its initial state and `TRANSITIONS`, the one table
of which state may follow which. Each frame a skill first decides its next state from the world
(`_decide`, the transitions in one place) and then acts in the state it is in (`_act`). Every
change of state records why, so the viewer and the log can explain what the robot did.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from enum import StrEnum
from typing import Any, ClassVar

import numpy as np

from smallsize.tactics.base import Intent

__all__ = ["IllegalTransition", "Skill", "make_intent"]

MAX_KICK = 6.5  # m/s, the rules' ball speed limit (3D); the kicker is never asked for more
# m/s, the default robot's strongest chip (RobotSpec.max_chip_speed): the chip planners' default
# (skills/chip.ChipParams.max_speed). Intents cap chips at the rules' MAX_KICK only; a robot with
# a weaker chip kicker caps the command itself, as the simulated one does.
MAX_CHIP = 3.0


class IllegalTransition(RuntimeError):
    """A skill tried a change of state its transition table does not allow (a bug)."""


class Skill:
    """Base of the skill state machines. Subclasses set States, INITIAL and TRANSITIONS."""

    name: ClassVar[str] = "skill"
    INITIAL: ClassVar[StrEnum]
    TRANSITIONS: ClassVar[Mapping[StrEnum, frozenset[StrEnum]]]

    def __init__(self) -> None:
        self.state: StrEnum = self.INITIAL
        self.why = "start"
        self.since: float | None = None  # time the current state was entered
        self.history: list[tuple[float, str, str]] = []  # (t, state, why), newest last
        self.debug: dict[str, Any] = {}

    def go(self, new: StrEnum, why: str, t: float) -> None:
        """Change state (a no-op when already there); the table must allow it."""
        if new == self.state:
            return
        allowed = self.TRANSITIONS.get(self.state, frozenset())
        if new not in allowed:
            raise IllegalTransition(f"{self.name}: {self.state} -> {new} is not allowed ({why})")
        self.state, self.why, self.since = new, why, t
        self.history.append((t, str(new), why))
        del self.history[:-20]

    def reset(self, t: float | None = None, why: str = "reset") -> None:
        """Back to the initial state (always allowed)."""
        if self.state != self.INITIAL:
            self.history.append((t or 0.0, str(self.INITIAL), why))
        self.state, self.why, self.since = self.INITIAL, why, t

    def time_in_state(self, t: float) -> float:
        if self.since is None:
            self.since = t
        return t - self.since

    def describe(self) -> dict[str, Any]:
        return {"skill": self.name, "state": str(self.state), "why": self.why, **self.debug}


def _finite_or(value, default: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return default
    return v if math.isfinite(v) else default


def make_intent(
    pos,
    heading: float | None = None,
    *,
    fallback=(0.0, 0.0),
    kick_speed: float = 0.0,
    kick_angle_deg: float = 0.0,
    dribbler_rpm: float = 0.0,
    avoid_ball: bool = False,
    max_speed: float | None = None,
    allow_own_defense_area: bool = False,
    allow_their_defense_area: bool = False,
    priority: int = 0,
    label: str = "",
) -> Intent:
    """An Intent that is always valid: a non-finite position falls back (normally to the robot's
    own position), a non-finite heading becomes None, kicks are clamped to the kicker's limits.
    """
    p = np.asarray(pos, dtype=float).reshape(-1)
    if p.size != 2 or not np.all(np.isfinite(p)):
        p = np.asarray(fallback, dtype=float).reshape(-1)[:2]
        if p.size != 2 or not np.all(np.isfinite(p)):
            p = np.zeros(2)
    h = None if heading is None or not math.isfinite(float(heading)) else float(heading)
    angle = min(max(_finite_or(kick_angle_deg, 0.0), 0.0), 80.0)
    kick = min(max(_finite_or(kick_speed, 0.0), 0.0), MAX_KICK)
    if max_speed is not None:
        max_speed = _finite_or(max_speed, 0.0)
        max_speed = None if max_speed <= 0.0 else max_speed
    return Intent(
        pos=(float(p[0]), float(p[1])),
        heading=h,
        avoid_ball=avoid_ball,
        max_speed=max_speed,
        allow_own_defense_area=allow_own_defense_area,
        allow_their_defense_area=allow_their_defense_area,
        kick_speed=kick,
        kick_angle_deg=angle if kick > 0.0 else 0.0,
        dribbler_rpm=max(_finite_or(dribbler_rpm, 0.0), 0.0),
        priority=priority,
        label=label,
    )
