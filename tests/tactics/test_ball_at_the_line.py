"""A ball at the touch line or in a corner is taken in open play (simulator, ground truth).

On the asked aim (at their goal) the spot behind such a ball lies beyond the field's run-off:
the approach used to wait there for ever. It now takes the ball from the nearest legal side."""

from __future__ import annotations

import math

import pytest
from ball_helpers import place, settle, sim_b

from smallsize.sim.scenario import TacticRunner
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.tactics.steal import Steal, StealState


@pytest.mark.parametrize(
    ("ball", "start"),
    [((3.68, -2.88), (2.5, -1.5)), ((4.35, 2.85), (3.0, 1.5)), ((0.5, 2.9), (0.0, 1.5))],
)
def test_steal_takes_a_ball_lying_at_the_touch_line(ball, start):
    sim = sim_b(blue=1, yellow=1)
    place(sim, BLUE, 0, start)
    place(sim, YELLOW, 0, (4.2, 0.0), math.pi)
    sim.teleport_ball((*ball, 0.0215))
    settle(sim)
    steal = Steal()
    runner = TacticRunner(sim, BLUE, {0: steal})
    for _ in range(240):  # 4 s
        out = runner.step()
        if steal.state == StealState.HAVE:
            break
    assert steal.state == StealState.HAVE, runner.intents[0].label
    assert any(t.team == BLUE for t in out.truth.touches)
