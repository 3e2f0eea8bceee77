"""The scripted opponent in its own process: the same commands as inline, errors reported."""

from __future__ import annotations

import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim.match import MatchConfig, run_match
from smallsize.sim.opponent_process import OpponentProcess
from smallsize.sim.opponents import make_opponent
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.world.command import RobotCommand

FIELD = FieldGeometry.division_b()


def test_the_process_gives_the_inline_opponents_commands_frame_for_frame():
    sim = Simulator(FIELD, blue=6, yellow=6, seed=4, realism="realistic")
    inline = make_opponent("wall", YELLOW, FIELD, seed=5, perception_delay=3)
    blue = [RobotCommand(i, forward=0.5, angular=0.3) for i in range(6)]
    commands: dict = {}
    with OpponentProcess("wall", YELLOW, FIELD, seed=5, perception_delay=3) as proc:
        for _ in range(400):
            out = sim.step(commands)
            proc.submit(out.truth, out.referee)
            expected = tuple(inline.step(out.truth, out.referee))
            got = proc.result()
            assert got == expected
            commands = {BLUE: blue, YELLOW: got}
    assert any(c.forward or c.left for c in got)  # the opponent did move


def test_an_opponent_that_cannot_start_is_a_clear_error():
    with OpponentProcess("no-such-opponent", YELLOW, FIELD) as proc:
        sim = Simulator(FIELD, blue=1, yellow=1, seed=0)
        out = sim.step({})
        with pytest.raises(RuntimeError, match="no-such-opponent"):
            proc.submit(out.truth, out.referee)
            proc.result()


def test_a_match_is_the_same_with_the_opponent_in_its_own_process():
    runs = [
        run_match(MatchConfig(opponent="naive", seed=2, half_s=4.0, opponent_process=p))
        for p in (False, True)
    ]
    assert runs[0].frames == runs[1].frames
    a, b = (dict(r.summary) for r in runs)
    for s in (a, b):
        s.pop("wall_seconds")
    assert a == b
