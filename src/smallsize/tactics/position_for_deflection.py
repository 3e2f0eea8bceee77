"""position_for_deflection [region]: support, get open for a one-touch redirect.

A supporter on the paper's one-touch pass-and-shoot field, k(c) min(a, b) / t (the pass-to-shot
angle between 45 and 90 degrees is best), placed by the team's `SupportPlanner` like
position_for_pass (evaluation/pass_fields.py, evaluation/supporters.py). Without a region: in
front of their defense area, where a redirect reaches the goal at once.
"""

from __future__ import annotations

from smallsize.strategy.play import TacticCall
from smallsize.tactics.base import TacticContext
from smallsize.tactics.position_for_pass import PassSupportTactic

__all__ = ["PositionForDeflection", "build"]


class PositionForDeflection(PassSupportTactic):
    name = "position_for_deflection"
    label = "position for deflection"
    kind = "one_touch"

    def default_region(self, ctx: TacticContext):
        f = ctx.world.field
        front = f.half_length - f.penalty_area_depth
        return ("rect", front - 1.2, -0.45 * f.field_width, front - 0.3, 0.45 * f.field_width)


def build(call: TacticCall) -> PositionForDeflection:
    return PositionForDeflection(call.get("region"))
