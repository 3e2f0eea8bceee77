"""The parsed, typed form of a play: what `playbook_lang` produces and the selector runs.

Everything is a frozen dataclass. Coordinates stay symbolic (a `Point` knows its frame) until a
tactic resolves them against the ball and the field it is playing on, so one play file serves
Division A and Division B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

__all__ = [
    "MAX_ROLES",
    "OROLE_SELECTORS",
    "Arg",
    "DoneRule",
    "Frame",
    "Keyword",
    "Number",
    "ORole",
    "ORoleRef",
    "Play",
    "PlayStatus",
    "Point",
    "Predicate",
    "Region",
    "Role",
    "RoleRef",
    "TacticCall",
]

MAX_ROLES = 10  # Division A: 11 robots, the goalie is not a role
OROLE_SELECTORS = (
    "best_shot",
    "most_downfield",
    "most_upfield",
    "closest_to_ball",
    "closest_to_shot",
    "best_pass",
    "goalie",
)


class PlayStatus(StrEnum):
    """How a play ended (the DONE statuses and the credit outcomes)."""

    SUCCEEDED = "succeeded"
    FAILED = "failed"
    ABORTED = "aborted"
    COMPLETED = "completed"


class Frame(StrEnum):
    """How a point's numbers are read."""

    ABSOLUTE = "absolute"  # metres, team frame (our goal at -x)
    BALL = "ball"  # metres, relative to the ball   ({B dx dy})
    FIELD = "field"  # fractions of the half length / half width  ({F fx fy})


@dataclass(frozen=True)
class Number:
    value: float
    integer: bool = False  # written without a decimal point or exponent

    def __str__(self) -> str:
        return str(int(self.value)) if self.integer else repr(self.value)


def _mirror_sign(mirror: bool, ball_y: float) -> float:
    return -1.0 if mirror and ball_y < 0.0 else 1.0


@dataclass(frozen=True)
class Point:
    """``{x y}``; ``{B x y}`` ball-relative; ``{F x y}`` field fractions; ``S`` mirrors.

    With ``S`` (side) the point is written for a ball at y >= 0 and its y is negated when the ball
    is at y < 0, so one corner play covers both corners.
    """

    x: float
    y: float
    frame: Frame = Frame.ABSOLUTE
    mirror: bool = False

    def resolve(
        self, ball: tuple[float, float], half_length: float, half_width: float
    ) -> tuple[float, float]:
        """The point in metres (team frame) for a ball at ``ball`` on the given field."""
        x, y = self.x, self.y
        if self.frame is Frame.FIELD:
            x, y = x * half_length, y * half_width
        y *= _mirror_sign(self.mirror, ball[1])
        if self.frame is Frame.BALL:
            x, y = x + ball[0], y + ball[1]
        return (x, y)

    def __str__(self) -> str:
        letters = {Frame.ABSOLUTE: "", Frame.BALL: "B", Frame.FIELD: "F"}[self.frame]
        letters += "S" if self.mirror else ""
        head = f"{letters} " if letters else ""
        return f"{{{head}{self.x:g} {self.y:g}}}"


@dataclass(frozen=True)
class Region:
    """``{rect x1 y1 x2 y2}`` (two corners) or ``{circle x y r}``, with a point's frame letters.

    The frame applies to the corners and the centre; a circle's radius is always metres.
    """

    shape: str  # "rect" | "circle"
    values: tuple[float, ...]
    frame: Frame = Frame.ABSOLUTE
    mirror: bool = False

    def resolve(
        self, ball: tuple[float, float], half_length: float, half_width: float
    ) -> tuple[float, ...]:
        """``(xmin, ymin, xmax, ymax)`` for a rect, ``(cx, cy, r)`` for a circle, in metres."""
        if self.shape == "circle":
            cx, cy, r = self.values
            p = Point(cx, cy, self.frame, self.mirror).resolve(ball, half_length, half_width)
            return (p[0], p[1], r)
        x1, y1, x2, y2 = self.values
        a = Point(x1, y1, self.frame, self.mirror).resolve(ball, half_length, half_width)
        b = Point(x2, y2, self.frame, self.mirror).resolve(ball, half_length, half_width)
        return (min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1]))

    def __str__(self) -> str:
        letters = {Frame.ABSOLUTE: "", Frame.BALL: " B", Frame.FIELD: " F"}[self.frame]
        letters += " S" if self.mirror else ""
        return "{" + self.shape + letters + " " + " ".join(f"{v:g}" for v in self.values) + "}"


@dataclass(frozen=True)
class RoleRef:
    """Another role of the same play (``pass 2``)."""

    role: int

    def __str__(self) -> str:
        return str(self.role)


@dataclass(frozen=True)
class ORoleRef:
    """An opponent role declared with OROLE (``mark 1 shot``)."""

    orole: int

    def __str__(self) -> str:
        return str(self.orole)


@dataclass(frozen=True)
class Keyword:
    word: str

    def __str__(self) -> str:
        return self.word


Arg = Number | Point | Region | RoleRef | ORoleRef | Keyword


@dataclass(frozen=True)
class TacticCall:
    """One tactic line of a role: ``defend_point {F -0.6 0} 0 0.7``.

    ``args`` are the positional arguments as written; ``bound`` pairs every parameter of the
    tactic's spec with its argument (or the spec's default, None when it has none); ``options``
    holds the ``name=value`` options that were written, ``flags`` the bare keyword flags.
    """

    name: str
    args: tuple[Arg, ...]
    line: int
    file: str = ""
    flags: frozenset[str] = frozenset()
    options: tuple[tuple[str, Arg], ...] = ()
    bound: tuple[tuple[str, Arg | None], ...] = ()
    active: bool = False  # a ball-handling tactic (TacticSpec.active)

    def get(self, name: str, default: Arg | None = None) -> Arg | None:
        """A bound parameter or option by name (its default when not written)."""
        for k, v in self.options:
            if k == name:
                return v
        for k, v in self.bound:
            if k == name:
                return default if v is None else v
        return default

    def same_call(self, other: TacticCall) -> bool:
        """Same tactic with the same arguments, wherever it was written (a role whose next step
        repeats its tactic can keep the running tactic object)."""
        return (self.name, self.args, self.flags, self.options) == (
            other.name,
            other.args,
            other.flags,
            other.options,
        )

    def number(self, name: str, default: float = math.nan) -> float:
        v = self.get(name)
        return v.value if isinstance(v, Number) else default

    def has_flag(self, flag: str) -> bool:
        return flag in self.flags

    def role_refs(self) -> tuple[int, ...]:
        return tuple(a.role for a in self.args if isinstance(a, RoleRef))

    def orole_refs(self) -> tuple[int, ...]:
        return tuple(a.orole for a in self.args if isinstance(a, ORoleRef))

    def __str__(self) -> str:
        parts = [self.name, *(str(a) for a in self.args), *sorted(self.flags)]
        parts += [f"{k}={v}" for k, v in self.options]
        return " ".join(parts)


@dataclass(frozen=True)
class Predicate:
    """``name``, ``!name`` or ``name{1.5}`` on an APPLICABLE or DONE line."""

    name: str
    args: tuple[float, ...] = ()
    negated: bool = False
    line: int = 0
    col: int = 0

    def __str__(self) -> str:
        text = ("!" if self.negated else "") + self.name
        if self.args:
            text += "{" + " ".join(f"{a:g}" for a in self.args) + "}"
        return text


Condition = tuple[Predicate, ...]  # a conjunction


@dataclass(frozen=True)
class DoneRule:
    """``DONE <status> <pred> ...``: the play ends with ``status`` when all predicates hold."""

    status: PlayStatus
    conditions: Condition
    line: int


@dataclass(frozen=True)
class ORole:
    """``OROLE <n> <selector>``: opponent role n is the opponent the selector picks."""

    number: int
    selector: str
    line: int


@dataclass(frozen=True)
class Role:
    """``ROLE <n>`` and its tactic sequence (one per step; the last one repeats)."""

    number: int
    tactics: tuple[TacticCall, ...]
    line: int

    def tactic(self, step: int) -> TacticCall:
        return self.tactics[min(step, len(self.tactics) - 1)]


@dataclass(frozen=True)
class Play:
    """One parsed and validated play."""

    name: str
    file: str
    line: int
    applicable: tuple[Condition, ...]  # alternatives; each a conjunction
    done: tuple[DoneRule, ...] = ()
    timeout: float = 25.0  # s of normal play
    roles: tuple[Role, ...] = ()  # ROLE 1, 2, ... in order
    oroles: tuple[ORole, ...] = ()
    fill: tuple[TacticCall, ...] = ()  # this play's FILL list (overrides the playbook's)

    @property
    def n_steps(self) -> int:
        """Number of steps: the longest role sequence."""
        return max((len(r.tactics) for r in self.roles), default=0)

    @property
    def min_roles(self) -> int:
        """Fewest field robots this play needs: 1, or the highest role another role refers to."""
        refs = [n for r in self.roles for t in r.tactics for n in t.role_refs()]
        return max([1, *refs])

    def role(self, number: int) -> Role:
        return self.roles[number - 1]

    def tactic(self, role: int, step: int) -> TacticCall:
        return self.roles[role - 1].tactic(step)

    def active_role(self, step: int) -> int | None:
        """The lowest-numbered role whose tactic at ``step`` is a ball-handling one, or None."""
        for r in self.roles:
            if r.tactic(step).active:
                return r.number
        return None

    def __str__(self) -> str:
        return f"PLAY {self.name} ({self.file}:{self.line})"
