"""A playbook: the plays a team may choose from, their prior weights, and the fill-in list.

Roles and team size
-------------------
A play names its roles ROLE 1 .. ROLE k (k <= 10), in priority order; role 1 is written as the
play's active (ball) role. The goalie is never a role: it always runs ``goalie`` and is taken out
before roles are handed out. With n field robots (the robots on the field minus the goalie):

- n < k: roles n+1 .. k are dropped (the highest numbers go first, so write roles in priority
  order). A play is not applicable at all when n is below `Play.min_roles` (the highest role
  another role refers to, e.g. ``pass 3`` needs 3 field robots).
- n > k: robots k+1 .. n take fill-in roles, one tactic each, from the play's own ``FILL`` list if
  it has one, else from the playbook's. The list is used in order and its last entry repeats when
  it runs out. A fill role is numbered after the play's roles (k+1, k+2, ...) and never advances:
  its single tactic is its whole sequence.

Opponent roles used by fill entries (``FILL mark 8 shot``) are declared in the playbook with
``OROLE <n> <selector>``; their numbers must not clash with the OROLEs of any play in it. All
OROLEs of the running play and the playbook are resolved together in increasing number, each
selector taking the best opponent not already taken by a lower number, so ``OROLE 1
most_downfield`` and ``OROLE 8 most_downfield`` name two different opponents.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from smallsize.strategy.play import ORole, Play, Role, TacticCall

__all__ = ["Playbook", "PlaybookEntry"]


@dataclass(frozen=True)
class PlaybookEntry:
    """One ``<weight> <play name>`` line."""

    play: Play
    weight: float  # the prior weight w0
    line: int


@dataclass(frozen=True)
class Playbook:
    """A parsed, validated playbook (see the module docstring for roles and fill-ins)."""

    entries: tuple[PlaybookEntry, ...]
    fill: tuple[TacticCall, ...] = ()
    oroles: tuple[ORole, ...] = ()
    file: str = ""

    def __post_init__(self) -> None:
        names = [e.play.name for e in self.entries]
        if len(set(names)) != len(names):
            raise ValueError("a playbook lists each play once")

    def __iter__(self) -> Iterator[PlaybookEntry]:
        return iter(self.entries)

    def __len__(self) -> int:
        return len(self.entries)

    def __contains__(self, name: object) -> bool:
        return any(e.play.name == name for e in self.entries)

    @property
    def plays(self) -> tuple[Play, ...]:
        return tuple(e.play for e in self.entries)

    def names(self) -> tuple[str, ...]:
        return tuple(e.play.name for e in self.entries)

    def play(self, name: str) -> Play:
        for e in self.entries:
            if e.play.name == name:
                return e.play
        raise KeyError(name)

    def prior_weight(self, name: str) -> float:
        for e in self.entries:
            if e.play.name == name:
                return e.weight
        raise KeyError(name)

    def roles_for(self, play: Play, n_field_robots: int) -> tuple[Role, ...]:
        """The roles to hand out to ``n_field_robots`` robots, in priority order, with fill-ins."""
        n = max(0, int(n_field_robots))
        roles = play.roles[:n]
        extra = n - len(roles)
        fill = play.fill or self.fill
        if extra <= 0 or not fill:
            return roles
        k = len(play.roles)
        added = []
        for i in range(extra):
            call = fill[min(i, len(fill) - 1)]
            added.append(Role(number=k + 1 + i, tactics=(call,), line=call.line))
        return roles + tuple(added)

    def oroles_for(self, play: Play) -> tuple[ORole, ...]:
        """The running play's OROLEs and the playbook's, in resolution order (by number)."""
        return tuple(sorted(play.oroles + self.oroles, key=lambda o: o.number))
