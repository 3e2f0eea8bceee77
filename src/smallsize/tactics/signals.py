"""Passer/receiver signalling (seed paper IV): the passer announces where, how and when the ball
comes; the receiver says when it is in position; the passer kicks when the receiver is ready or
the chance decays. One board per team, owned by the Team, shared through TacticContext.shared.
"""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class PassPlan:
    """A pass as the passer announced it (team-normalized frame)."""

    passer_id: int
    receiver_id: int
    target: tuple[float, float]  # where the receiver should meet the ball
    kind: str  # "flat", "chip", "one_touch", "header"
    speed: float  # m/s, planned kick speed
    eta: float  # s, expected arrival time at the target (match time)
    announced_t: float
    kicked_t: float | None = None  # set once the ball is kicked
    receiver_ready: bool = False
    # For one-touch and header passes: where the receiver should redirect the ball to.
    shot_target: tuple[float, float] | None = None


class PassBoard:
    """The team's current pass plans, by passer."""

    def __init__(self) -> None:
        self._plans: dict[int, PassPlan] = {}

    def announce(self, plan: PassPlan) -> None:
        old = self._plans.get(plan.passer_id)
        if old is not None and old.receiver_id == plan.receiver_id:
            plan = replace(plan, receiver_ready=old.receiver_ready)
        self._plans[plan.passer_id] = plan

    def kicked(self, passer_id: int, t: float) -> None:
        if passer_id in self._plans:
            self._plans[passer_id] = replace(self._plans[passer_id], kicked_t=t)

    def set_ready(self, receiver_id: int, ready: bool) -> None:
        for k, plan in self._plans.items():
            if plan.receiver_id == receiver_id:
                self._plans[k] = replace(plan, receiver_ready=ready)

    def for_receiver(self, receiver_id: int) -> PassPlan | None:
        return next((p for p in self._plans.values() if p.receiver_id == receiver_id), None)

    def by_passer(self, passer_id: int) -> PassPlan | None:
        return self._plans.get(passer_id)

    def cancel(self, passer_id: int) -> None:
        self._plans.pop(passer_id, None)

    def expire(self, t: float, after: float = 3.0) -> None:
        """Forget passes whose ball should have arrived long ago."""
        for k in [k for k, p in self._plans.items() if t > p.eta + after]:
            del self._plans[k]

    def plans(self) -> list[PassPlan]:
        return list(self._plans.values())
