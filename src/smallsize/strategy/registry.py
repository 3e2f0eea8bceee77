"""Registries the playbook language validates against: predicates and tactics by name.

The parser knows no predicate and no tactic by itself. The caller hands it a `PredicateRegistry`
(name -> the arguments a world predicate takes) and a `TacticRegistry` (name -> the positional
arguments, optional ones, keyword flags and ``name=value`` options a tactic takes). The defaults
(`smallsize.strategy.defaults`) hold the CMDragons vocabulary of ../shared/reference/algorithms.md
§1.1-§1.2 plus the game-state predicates; the evaluation and tactics layers implement those names.

The predicate side is also the interface to the world-predicate layer: `PredicateRegistry.bind`
turns a table of implementations into the ``evaluate(name, args) -> bool`` callback the play
selector calls, and checks that every registered predicate has an implementation.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any, Generic, TypeVar

from smallsize.strategy.errors import did_you_mean

__all__ = [
    "ArgKind",
    "Evaluator",
    "ParamSpec",
    "PredicateRegistry",
    "PredicateSpec",
    "TacticRegistry",
    "TacticSpec",
]

# evaluate(predicate name, its arguments) -> bool. Negation is applied by the caller (the play
# selector), so an implementation only answers the plain predicate.
Evaluator = Callable[[str, tuple[float, ...]], bool]


class ArgKind(StrEnum):
    """What one argument of a predicate or tactic is, as written in a play file."""

    NUMBER = "number"  # 1.5, -0.3 (SI units: m, s, rad, m/s)
    INTEGER = "integer"  # 3
    POINT = "point"  # {x y}, {B dx dy}, {F fx fy}, with S to mirror by the ball's side
    REGION = "region"  # {rect x1 y1 x2 y2}, {circle x y r}, same frame letters as a point
    ROLE = "role"  # a role of the same play, by number: pass 2
    OROLE = "orole"  # an opponent role declared with OROLE, by number: mark 1 shot
    KEYWORD = "keyword"  # one word out of `choices`: shoot aim


@dataclass(frozen=True)
class ParamSpec:
    """One argument: its name, its kind and, for optional ones, the default."""

    name: str
    kind: ArgKind
    optional: bool = False
    default: Any = None  # for tactics a parsed Arg (e.g. Number(0.0)); for predicates a number
    choices: tuple[str, ...] = ()  # the words a KEYWORD argument accepts
    minimum: float | None = None  # inclusive bounds for NUMBER / INTEGER
    maximum: float | None = None
    unit: str = ""  # "m", "s", "m/s", "rad" ... shown in error messages
    doc: str = ""

    def __post_init__(self) -> None:
        if self.kind is ArgKind.KEYWORD and not self.choices:
            raise ValueError(f"keyword parameter {self.name!r} needs choices")
        if self.kind is not ArgKind.KEYWORD and self.choices:
            raise ValueError(f"only keyword parameters have choices ({self.name!r})")

    def describe(self) -> str:
        """``"dmax (number, m)"``, ``"mode (one of aim, noaim, deflect)"``."""
        if self.kind is ArgKind.KEYWORD:
            what = "one of " + ", ".join(self.choices)
        elif self.unit:
            what = f"{self.kind.value}, {self.unit}"
        else:
            what = self.kind.value
        return f"{self.name} ({what})"


def _check_params(owner: str, params: tuple[ParamSpec, ...]) -> None:
    seen_optional = False
    names: set[str] = set()
    for p in params:
        if p.name in names:
            raise ValueError(f"{owner}: duplicate parameter {p.name!r}")
        names.add(p.name)
        if p.optional:
            seen_optional = True
        elif seen_optional:
            raise ValueError(f"{owner}: required parameter {p.name!r} after an optional one")


@dataclass(frozen=True)
class PredicateSpec:
    """A world predicate: ``name`` or ``name{arg ...}``; arguments are numbers or integers."""

    name: str
    params: tuple[ParamSpec, ...] = ()
    doc: str = ""
    category: str = ""  # "game state", "possession", "ball region", "count"; for documentation

    def __post_init__(self) -> None:
        _check_params(self.name, self.params)
        for p in self.params:
            if p.kind not in (ArgKind.NUMBER, ArgKind.INTEGER):
                raise ValueError(f"{self.name}: predicate arguments are numbers ({p.name!r})")
            if p.optional:
                raise ValueError(f"{self.name}: predicate arguments are not optional")

    @property
    def arity(self) -> int:
        return len(self.params)


@dataclass(frozen=True)
class TacticSpec:
    """A tactic: positional parameters (required first, then optional), flags and options.

    A play line is ``name <positional ...> [flag ...] [option=value ...]``; flags and options may
    appear anywhere after the name. ``active`` marks ball-handling tactics: the play's active role
    at a step is the lowest-numbered role whose tactic at that step is active, and that tactic's
    outcome drives the play's sequencing (algorithms.md §1.1).
    """

    name: str
    params: tuple[ParamSpec, ...] = ()
    flags: frozenset[str] = frozenset()
    options: tuple[ParamSpec, ...] = ()
    active: bool = False
    doc: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "flags", frozenset(self.flags))
        _check_params(self.name, self.params)
        words = {c for p in self.params for c in p.choices}
        clash = words & self.flags
        if clash:
            raise ValueError(f"{self.name}: {sorted(clash)} are both flags and keyword choices")
        for o in self.options:
            if not o.optional:
                raise ValueError(f"{self.name}: option {o.name!r} must be optional")
            if o.kind in (ArgKind.ROLE, ArgKind.OROLE):
                raise ValueError(f"{self.name}: option {o.name!r} cannot be a role reference")

    @property
    def required(self) -> tuple[ParamSpec, ...]:
        return tuple(p for p in self.params if not p.optional)

    def option(self, name: str) -> ParamSpec | None:
        return next((o for o in self.options if o.name == name), None)

    def signature(self) -> str:
        """``"defend_point <center> [dmin] [dmax]"``, for error messages and documentation."""
        parts = [self.name]
        for p in self.params:
            parts.append(f"[{p.name}]" if p.optional else f"<{p.name}>")
        parts += [f"[{f}]" for f in sorted(self.flags)]
        parts += [f"[{o.name}=<{o.kind.value}>]" for o in self.options]
        return " ".join(parts)


S = TypeVar("S", PredicateSpec, TacticSpec)


class _Registry(Generic[S]):
    _what = "entry"

    def __init__(self, specs: Iterable[S] = ()) -> None:
        self._specs: dict[str, S] = {}
        for s in specs:
            self.register(s)

    def register(self, spec: S, *, replace: bool = False) -> None:
        if spec.name in self._specs and not replace:
            raise ValueError(f"{self._what} {spec.name!r} is already registered")
        self._specs[spec.name] = spec

    def remove(self, name: str) -> None:
        del self._specs[name]

    def get(self, name: str) -> S | None:
        return self._specs.get(name)

    def __getitem__(self, name: str) -> S:
        return self._specs[name]

    def __contains__(self, name: object) -> bool:
        return name in self._specs

    def __iter__(self) -> Iterator[S]:
        return iter(self._specs.values())

    def __len__(self) -> int:
        return len(self._specs)

    def names(self) -> tuple[str, ...]:
        return tuple(sorted(self._specs))

    def suggest(self, name: str) -> str:
        """``"; did you mean 'x'?"`` or ``""``."""
        return did_you_mean(name, self._specs)


class PredicateRegistry(_Registry[PredicateSpec]):
    """World predicates by name."""

    _what = "predicate"

    def bind(
        self, impls: Mapping[str, Callable[..., bool]], *, require_all: bool = True
    ) -> Evaluator:
        """An ``evaluate(name, args)`` callback from ``{name: fn(*args) -> bool}``.

        Raises ``ValueError`` for an implementation of an unregistered name, for an arity that
        does not match, or (with ``require_all``) for a registered predicate left without one.
        """
        unknown = sorted(set(impls) - set(self._specs))
        if unknown:
            hints = "".join(f"\n  {n}{self.suggest(n)}" for n in unknown)
            raise ValueError(f"implementations for unregistered predicates:{hints}")
        if require_all:
            missing = sorted(set(self._specs) - set(impls))
            if missing:
                raise ValueError("no implementation for predicates: " + ", ".join(missing))
        table = dict(impls)

        def evaluate(name: str, args: tuple[float, ...]) -> bool:
            fn = table.get(name)
            if fn is None:
                raise KeyError(f"no implementation for predicate {name!r}")
            return bool(fn(*args))

        return evaluate


class TacticRegistry(_Registry[TacticSpec]):
    """Tactics by name."""

    _what = "tactic"
