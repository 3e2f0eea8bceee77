"""header: meet a chipped ball where it comes down through half the robot's height and deflect
it into the goal without kicking (the paper's "header", V-B).

The robot waits where it stands (offering a "header" point so the passer's chip_pass chips to
its face at that height), and once the chip is in the air it drives to where the predicted
flight crosses `header_height` on the way down, with the heading of pure reflection (beta = 0,
gamma = 1: the bisector of the incoming ball and the target), or, where the team has calibrated
its one-touch model (ctx.shared, config/team.toml), with that model and no kick: the
simulator's face keeps only about a third of the ball's normal speed, which pure reflection
gets wrong by 20 deg and more. It does not kick. With the default robot's 3 m/s chip kicker a
header pass is at most about 0.85 m long.

Tactic states as for one_touch (WAITING -> REDIRECTING -> DONE / FAILED); the angle rule that
sends a one-touch to receive-turn-shoot does not apply.
"""

from __future__ import annotations

from smallsize.strategy.play import TacticCall
from smallsize.tactics.one_touch import OneTouch

__all__ = ["Header", "build"]


class Header(OneTouch):
    name = "header"
    header = True
    kind = "header"


def build(call: TacticCall) -> Header:
    return Header()
