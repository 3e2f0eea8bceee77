"""active_def: go to the ball and clear it, or steal it when an opponent has it.

The choice follows the ball: an opponent holding it (tactics/steal.holder) means steal, a loose
ball or ours means clear (tactics/clear.py). A change of mind needs `switch_time` of the new
situation, so the robot does not flip between the two on a contested ball.

Tactic states (`ActiveDef.TRANSITIONS`):

    CLEAR <-> STEAL  (after switch_time of the other situation)
    CLEAR --cleared--> DONE (Succeeded); STEAL --ball taken--> DONE (Succeeded)

Status: the running sub-tactic's (BUSY at the ball), SUCCEEDED once done.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from smallsize.skills.play_ball import BallTracker
from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import Intent, Status, Tactic, TacticContext
from smallsize.tactics.clear import Clear
from smallsize.tactics.steal import Steal, holder
from smallsize.world.state import RobotState

__all__ = ["ActiveDef", "build"]


class ActiveDefState(StrEnum):
    CLEAR = "clear"
    STEAL = "steal"
    DONE = "done"


S = ActiveDefState


@dataclass(frozen=True)
class ActiveDefParams:
    switch_time: float = 0.3  # s the other situation must last before switching


class ActiveDef(Tactic):
    name = "active_def"
    is_active = True
    TRANSITIONS = {
        S.CLEAR: frozenset({S.STEAL, S.DONE}),
        S.STEAL: frozenset({S.CLEAR, S.DONE}),
        S.DONE: frozenset(),
    }

    def __init__(self, params: ActiveDefParams | None = None) -> None:
        super().__init__()
        self.params = params or ActiveDefParams()
        self.ball = BallTracker()
        self.clear = Clear()
        self.steal = Steal()
        self.state = S.CLEAR
        self.why = "start"
        self._other_since: float | None = None
        self.done_by: Tactic | None = None

    def go(self, new: ActiveDefState, why: str) -> None:
        if new == self.state:
            return
        if new not in self.TRANSITIONS[self.state]:
            raise RuntimeError(f"active_def: {self.state} -> {new} not allowed")
        self.state, self.why = new, why
        if new == S.CLEAR:
            self.clear = Clear()
        elif new == S.STEAL:
            self.steal = Steal()

    def _decide(self, ctx, robot) -> None:
        ball = self.ball.update(ctx.world)
        sub = self.clear if self.state == S.CLEAR else self.steal
        if self.state == S.DONE:
            return
        if sub.status == Status.SUCCEEDED:
            self.done_by = sub
            self.go(S.DONE, f"{sub.name} done")
            return
        if sub.status == Status.BUSY:
            self._other_since = None
            return  # at the ball: finish what was started
        want = S.STEAL if holder(ctx.world, ball) is not None else S.CLEAR
        if want == self.state:
            self._other_since = None
        elif self._other_since is None:
            self._other_since = ctx.t
        elif ctx.t - self._other_since >= self.params.switch_time:
            self._other_since = None
            self.go(want, "an opponent has the ball" if want == S.STEAL else "ball loose")

    def step(self, ctx: TacticContext, robot: RobotState) -> Intent:
        self._decide(ctx, robot)
        if self.state == S.DONE:
            self._status = Status.SUCCEEDED
            out = self.done_by.step(ctx, robot)
        else:
            sub = self.clear if self.state == S.CLEAR else self.steal
            out = sub.step(ctx, robot)
            self._status = sub.status
            if sub.status == Status.SUCCEEDED:
                self.done_by = sub
                self.go(S.DONE, f"{sub.name} done")
        self.debug = {"state": str(self.state), "why": self.why}
        return out

    def target(self, ctx: TacticContext) -> np.ndarray:
        return (self.clear if self.state != S.STEAL else self.steal).target(ctx)


def build(call: TacticCall) -> ActiveDef:
    return ActiveDef()
