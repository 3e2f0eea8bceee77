"""success / complete: report Succeeded (or Completed) at once, so the play advances.

Both are "active" in the registry: written as a role's step, they end that step for the whole
play. The robot meanwhile holds still where it is.
"""

from __future__ import annotations

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext
from smallsize.tactics.stop import Stop
from smallsize.world.state import RobotState

__all__ = ["Outcome", "build"]


class Outcome(Tactic):
    is_active = True

    def __init__(self, status: Status) -> None:
        super().__init__()
        if status not in (Status.SUCCEEDED, Status.COMPLETED):
            raise ValueError(f"an outcome tactic reports Succeeded or Completed, not {status}")
        self.name = "success" if status is Status.SUCCEEDED else "complete"
        self._status = status
        self._hold = Stop()

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        intent = self._hold.step(ctx, robot)
        return Intent(intent.pos, heading=intent.heading, label=self.name)

    def target(self, ctx: TacticContext) -> np.ndarray:
        return self._hold.target(ctx)

    def estimated_time(self, ctx: TacticContext, robot: RobotState) -> float:
        return 0.0


def build(call: TacticCall) -> Outcome:
    if call.name == "success":
        return Outcome(Status.SUCCEEDED)
    if call.name == "complete":
        return Outcome(Status.COMPLETED)
    raise ValueError(f"outcome.build handles 'success' and 'complete', not {call.name!r}")
