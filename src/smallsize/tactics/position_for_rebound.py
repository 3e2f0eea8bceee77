"""position_for_rebound [region]: support, wait for a rebound off their goalie.

A shot stopped by their keeper bounces back from their goal mouth, so the "pass" of the support
search comes from their goal centre; the point must also keep out of our ball's shot cone (not
block our own shooter) and have a shot of its own. Without a region: the band just outside
their defense area (the 0.2 m STOP distance plus room).
"""

from __future__ import annotations

import numpy as np

from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import TacticContext
from smallsize.tactics.position_for_pass import SupportTactic

__all__ = ["PositionForRebound", "build"]


class PositionForRebound(SupportTactic):
    name = "position_for_rebound"
    label = "position for rebound"
    kind = "rebound"

    def default_region(self, ctx: TacticContext):
        f = ctx.world.field
        front = f.half_length - f.penalty_area_depth
        hw = f.penalty_area_width / 2.0 + 0.4
        return ("rect", front - 0.9, -hw, front - 0.35, hw)

    def lane_from(self, ctx: TacticContext) -> np.ndarray:
        return ctx.world.field.their_goal_center


def build(call: TacticCall) -> PositionForRebound:
    return PositionForRebound(call.get("region"))
