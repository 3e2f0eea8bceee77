"""header: meet a chipped ball where it comes down through half the robot's height and deflect
it into the goal without kicking (the paper's "header", V-B).

The robot waits near where it stands (offering a "header" point so the passer's chip_pass chips to
its face at that height), and once the chip is in the air it goes to where the predicted
flight crosses `header_height` on the way down. The paper aims a header by pure reflection
(beta = 0, gamma = 1), a face that gives the ball back all its speed. The simulator's face does
not (measured: an airborne ball at 0.075 m keeps 0.0-0.5 of its normal speed, 0.25 on average,
depending on where in the physics sub-step the contact starts, and about 0.72 of its speed
along the face): a face standing still sent headers off at 1-2 m/s, scattered by tens of
degrees. So this header uses that measured face (`AIRBORNE_FACE`) and a run-up: it waits
`header_runup` behind its contact pose and drives through it as the ball comes, the face
adding (1 + e) x its speed to the ball's (the model's k), which makes the shot faster and its
direction less sensitive to the face's scatter. It does not kick. With the default robot's
3 m/s chip kicker a header pass is at most about 0.85 m long.

Tactic states as for one_touch (WAITING -> REDIRECTING -> DONE / FAILED); the angle rule that
sends a one-touch to receive-turn-shoot does not apply.
"""

from __future__ import annotations

from dataclasses import replace

from smallsize.skills.one_touch_aim import OneTouchParams
from smallsize.skills.redirect import RedirectParams
from smallsize.strategy.play import TacticCall
from smallsize.tactics.one_touch import OneTouch, OneTouchTacticParams

__all__ = ["AIRBORNE_FACE", "Header", "HeaderParams", "build"]

# The simulator's face against a ball at 0.075 m falling at 2 m/s, averaged over the sub-step
# phase (tests/tactics/test_header_face.py): normal restitution gamma, kept along the face
# beta + gamma.
AIRBORNE_FACE = OneTouchParams(beta=0.47, gamma=0.25)


# Our chips come down further than planned (simulator, header chips of 1.6-1.9 m: 0.1-0.25 m;
# they leave at 40-41 deg, not the 45 asked): the header waits this much further back too, so
# its run-up is still ahead of it when the ball comes.
CHIP_LONG = 0.15  # m
HEADER_SHOT_SPEED = 2.5  # m/s, a header's speed off the face (header bench: 1-3.5 m/s)
HEADER_POST_MARGIN = 0.15  # m inside the posts (bench, 30 runs: 0.08 -> 8, 0.15 -> 10 goals)


def HeaderParams(runup: float = 0.2) -> OneTouchTacticParams:  # noqa: N802 (a params factory)
    """One_touch's parameters for a header: the measured face and a run-up of `runup` m."""
    p = OneTouchTacticParams()
    return replace(
        p,
        redirect=replace(RedirectParams(), header_model=AIRBORNE_FACE, header_runup=runup),
        # A header leaves at 1-3.5 m/s, not a shot's 6: their keeper gets that much further
        # before it arrives, and the aim (goal_target's reach) allows for it; the face's
        # scatter (+-10 deg) wants the aim well inside the posts.
        aim=replace(p.aim, shot_speed=HEADER_SHOT_SPEED, post_margin=HEADER_POST_MARGIN),
    )


class Header(OneTouch):
    name = "header"
    header = True
    calibrated_header = False  # the team's calibration is of flat balls; use AIRBORNE_FACE
    kind = "header"

    def __init__(self, region=None, params: OneTouchTacticParams | None = None) -> None:
        super().__init__(region, params or HeaderParams())

    def wait_back(self) -> float:
        runup = self.redirect.params.header_runup
        return runup + CHIP_LONG if runup > 0.0 else 0.0


def build(call: TacticCall) -> Header:
    return Header()
