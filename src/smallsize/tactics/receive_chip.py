"""receive_chip [region]: get open in the region and take a chip pass once it rolls.

As receive_pass (tactics/receive_pass.py: offer a point, go to the passer's announced point,
report ready, take the ball onto the dribbler), except that the offered kind is "chip", the lane
from the ball need not be clear (the chip goes over blockers), and the ball is met only where
its predicted path is back on the ground: the intercept skips the points of the chip's flight
and hops (skills/intercept.plan_intercept keeps points below 5 cm).

States and status as for receive_pass.
"""

from __future__ import annotations

from smallsize.strategy.play import Region, TacticCall
from smallsize.tactics.receive_pass import ReceivePass

__all__ = ["ReceiveChip", "build"]


class ReceiveChip(ReceivePass):
    name = "receive_chip"
    kind = "chip"


def build(call: TacticCall) -> ReceiveChip:
    region = call.get("region")
    return ReceiveChip(region if isinstance(region, Region) else None)
