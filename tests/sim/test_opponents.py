"""Scripted opponents: they see the simulator's state late (like a team's vision), a failing
tactic does not stop them, and a match hands them its vision latency."""

from __future__ import annotations

import logging
import math

import numpy as np
import pytest

from smallsize.geom import FieldGeometry
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.sim import match as match_mod
from smallsize.sim.opponents import ScriptedOpponent, make_opponent
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import YELLOW
from smallsize.tactics import registry
from smallsize.tactics.shoot import Shoot

FIELD = FieldGeometry.division_b()
A, B = (1.0, 0.5), (-2.0, -1.0)  # the ball jumps from A to B
JUMP = 5  # at this frame


def truths(frames=12):
    """Simulator truths with two yellow robots; the ball teleported from A to B at JUMP."""
    sim = Simulator(FIELD, blue=0, yellow=2, auto_referee=False)
    sim.teleport_robot(YELLOW, 0, (-4.0, 0.0), 0.0)
    sim.teleport_robot(YELLOW, 1, (0.0, 0.0), 0.0)
    sim.teleport_ball((*A, 0.0215))
    out = []
    for k in range(frames):
        if k == JUMP:
            sim.teleport_ball((*B, 0.0215))
        out.append(sim.step({}).truth)
    return out


def referee(command=referee_pb2.Referee.FORCE_START, counter=1, goalie=0):
    msg = referee_pb2.Referee(
        packet_timestamp=0,
        stage=1,
        command=command,
        command_counter=counter,
        command_timestamp=0,
        blue_team_on_positive_half=True,  # yellow defends -x: no flip for it
    )
    for info in (msg.yellow, msg.blue):
        info.name, info.score, info.red_cards, info.yellow_cards = "t", 0, 0, 0
        info.timeouts, info.timeout_time, info.goalkeeper = 4, 300_000_000, goalie
    return msg


@pytest.fixture
def seen(monkeypatch):
    """What the opponent's tactics see: (frame time, ball xy) per tactic step."""
    log: list[tuple[float, np.ndarray]] = []
    build = registry.build

    def recording(call):
        tactic = build(call)
        inner = tactic.step

        def step(ctx, robot):
            log.append((ctx.world.t, np.array(ctx.world.ball.pos[:2], float)))
            return inner(ctx, robot)

        tactic.step = step
        return tactic

    monkeypatch.setattr(registry, "build", recording)
    return log


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_the_opponent_acts_on_the_truth_delay_frames_old(seen, delay):
    ts = truths()
    opp = ScriptedOpponent("naive", YELLOW, FIELD, perception_delay=delay)
    ref = referee()
    for k, truth in enumerate(ts):
        seen.clear()
        opp.step(truth, ref)
        assert seen, "no tactic stepped"
        old = ts[max(k - delay, 0)]
        for t, ball in seen:
            assert t == pytest.approx(old.t)
            assert ball == pytest.approx(old.ball_pos[:2], abs=1e-6)
        # The jump is seen exactly `delay` frames late.
        expect = B if k >= JUMP + delay else A
        assert seen[0][1] == pytest.approx(expect, abs=0.01), k


def test_the_default_is_no_delay_and_a_match_opponent_can_be_made_late(seen):
    ts = truths(4)
    opp = make_opponent("wall", YELLOW, FIELD, perception_delay=2)
    for k, truth in enumerate(ts):
        seen.clear()
        opp.step(truth, referee())
        assert seen[0][0] == pytest.approx(ts[max(k - 2, 0)].t)
    seen.clear()
    ScriptedOpponent("wall", YELLOW, FIELD).step(ts[-1], referee())
    assert seen[0][0] == pytest.approx(ts[-1].t)


def test_a_negative_delay_is_an_error():
    with pytest.raises(ValueError, match="perception_delay"):
        ScriptedOpponent("naive", YELLOW, FIELD, perception_delay=-1)
    with pytest.raises(ValueError, match="perception_delay"):
        make_opponent("wall", YELLOW, FIELD, perception_delay=-2)


def test_a_failing_tactic_does_not_stop_the_opponent(monkeypatch, caplog):
    ts = truths(3)

    def broken(self, ctx, robot):
        raise RuntimeError("boom")

    monkeypatch.setattr(Shoot, "step", broken)
    opp = ScriptedOpponent("naive", YELLOW, FIELD)
    with caplog.at_level(logging.ERROR, logger="smallsize.tactics.actuation"):
        for truth in ts:
            cmds = opp.step(truth, referee(goalie=0))
    # Robot 1 is the attacker (robot 0 keeps goal): its shoot tactic failed, yet both robots
    # got a command this frame.
    assert {c.robot_id for c in cmds} == {0, 1}
    assert any("shoot" in r.getMessage() and "failed" in r.getMessage() for r in caplog.records)
    attacker = next(c for c in cmds if c.robot_id == 1)
    assert all(math.isfinite(v) for v in (attacker.forward, attacker.left, attacker.angular))


class _Made(Exception):
    pass


@pytest.mark.parametrize(
    "realism,frames", [("realistic", math.ceil(0.045 / (1 / 60.0) - 1e-9)), ("perfect", 0)]
)
def test_a_match_gives_the_scripted_opponent_its_vision_latency_in_frames(
    monkeypatch, realism, frames
):
    made = {}

    def fake(kind, color, field, seed=0, perception_delay=0):
        made.update(kind=kind, color=color, perception_delay=perception_delay)
        raise _Made  # stop before the match is played

    monkeypatch.setattr(match_mod, "make_opponent", fake)
    monkeypatch.setattr(match_mod, "OpponentProcess", fake)  # the same arguments in a process
    for in_process in (False, True):
        made.clear()
        cfg = match_mod.MatchConfig(
            opponent="naive",
            realism=realism,
            half_s=1.0,
            team_size=2,
            opponent_process=in_process,
        )
        with pytest.raises(_Made):
            match_mod.run_match(cfg)
        assert made == {"kind": "naive", "color": YELLOW, "perception_delay": frames}
