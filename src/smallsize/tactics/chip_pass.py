"""chip_pass <role> [speed=<m/s>]: a chip pass over blocking robots to another role.

Everything a flat pass does (tactics/pass_ball.py: the receiver's offer, the announced plan,
waiting for ready or the chance to decay), but the ball is chipped: over the opponents near the
pass line, coming down early enough to roll to the receiver (skills/chip.plan_chip). A receiver
that offers a header (kind "header") gets a chip that comes down through half its height at its
face (skills/chip.plan_header_chip). The announced kind is "chip" or "header".

States and status as for `pass` (PREPARE -> KICKED -> AFTER, or FAILED).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from smallsize.skills.chip import ChipParams, blockers_along, plan_chip, plan_header_chip
from smallsize.skills.kick_ball import KickRequest
from smallsize.skills.play_ball import role_option, speed_option
from smallsize.strategy.play import TacticCall
from smallsize.tactics.pass_ball import PassBall, PassParams

__all__ = ["ChipPass", "build"]


class ChipPass(PassBall):
    name = "chip_pass"

    def __init__(
        self,
        receiver_role: int | None = None,
        speed: float | None = None,
        *,
        receiver_id: int | None = None,
        params: PassParams | None = None,
        chip: ChipParams | None = None,
    ) -> None:
        params = params or replace(PassParams(), kind="chip", chip_angle_deg=45.0, lane_room=0.0)
        super().__init__(receiver_role, speed, receiver_id=receiver_id, params=params)
        self.chip = chip or ChipParams()
        self.kind = "chip"
        self.chip_plan = None
        self._plan_key: tuple | None = None

    def kind_for(self, offered: str) -> str:
        # The receiver's offer says whether it wants a header; any other kind is a chip.
        return "header" if offered == "header" else "chip"

    def kick_request(self, ctx, robot, ball, target, may_kick) -> KickRequest:
        f = ctx.field
        d = float(np.hypot(*(target - ball.pos)))
        centre = math.atan2(*(target - ball.pos)[::-1])
        half = math.atan2(self.params.lateral_tol, max(d, 0.1))
        clear = tuple(
            round(c, 2) for c in blockers_along(ctx.world, ball.pos, target, params=self.chip)
        )
        key = (self.kind, round(d, 2), clear)
        if key == self._plan_key:
            plan = self.chip_plan  # the same chip as last frame: no new search
        else:
            plan = plan_header_chip(d, self.chip) if self.kind == "header" else None
            if plan is None:
                plan = plan_chip(d, f.ball_model, f.chip_model, clear, self.chip)
                if plan is None and clear:
                    plan = plan_chip(d, f.ball_model, f.chip_model, (), self.chip)
            self._plan_key = key
        self.chip_plan = plan
        if plan is None:
            speed, angle = self.chip.max_speed, 45.0  # out of reach: as far as a chip goes
        else:
            speed, angle = plan.speed, plan.angle_deg
        if self.speed is not None:
            speed = min(self.speed, self.chip.max_speed)
        self.plan_speed = speed
        return KickRequest(centre - half, centre + half, speed, angle, "delta", may_kick)

    def _eta_after_kick(self, distance: float, ctx) -> float:
        if self.chip_plan is not None and self.chip_plan.arrival_time is not None:
            return float(self.chip_plan.arrival_time)
        return super()._eta_after_kick(distance, ctx)


def build(call: TacticCall) -> ChipPass:
    return ChipPass(receiver_role=role_option(call, "target"), speed=speed_option(call))
