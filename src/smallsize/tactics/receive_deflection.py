"""receive_deflection [region]: take a deflection point in the region, tell the passer, and
redirect the pass at the goal at once (position_for_deflection + one_touch in one tactic).

The waiting point is the region's best one-touch point (the evaluation layer's point in
ctx.shared["pass_points"], else skills/passing.choose_receive_point with the paper's angular
preference k(c) for the pass-to-shot angle); the robot offers it as a "one_touch" point, stands
with the heading the one-touch model gives for the expected pass and reports ready; then it
plays as one_touch (tactics/one_touch.py).

States and status as for one_touch.
"""

from __future__ import annotations

from smallsize.strategy.play import Region, TacticCall
from smallsize.tactics.one_touch import OneTouch

__all__ = ["ReceiveDeflection", "build"]


class ReceiveDeflection(OneTouch):
    name = "receive_deflection"


def build(call: TacticCall) -> ReceiveDeflection:
    region = call.get("region")
    return ReceiveDeflection(region if isinstance(region, Region) else None)
