"""Team.step takes vision as UdpReceiver.drain() gives it, and measures the vision latency
when none is configured."""

from __future__ import annotations

import pytest

from smallsize.geom import FieldGeometry
from smallsize.sim.simulator import Simulator
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.team import Team, TeamConfig

FIELD = FieldGeometry.division_b()
SENDER = ("10.0.0.7", 10006)
DELAY = 0.02  # s from capture to our receive clock in these tests
POSES = {0: (-1.0, 0.5), 1: (0.5, -1.0)}


def frames(n=6):
    """n frames of the simulator's vision packets, with two blue robots and one yellow."""
    sim = Simulator(FIELD, blue=2, yellow=1, auto_referee=False)
    for rid, pos in POSES.items():
        sim.teleport_robot(BLUE, rid, pos, 0.0)
    sim.teleport_robot(YELLOW, 0, (2.0, 0.0), 3.14)
    sim.teleport_ball((0.0, 0.0, 0.0215))
    return [sim.step({}) for _ in range(n)]


def as_received(out):
    """The packets of one frame as (packet, sender, recv_time) tuples."""
    return [(p, SENDER, out.t + DELAY) for p in out.vision]


def test_step_accepts_drained_tuples_and_sees_the_robots():
    team = Team(BLUE, FIELD)
    for out in frames():
        res = team.step(as_received(out))
    assert {r.robot_id for r in res.world.ours} == set(POSES)
    for r in res.world.ours:
        assert tuple(r.pos) == pytest.approx(POSES[r.robot_id], abs=0.05)
    assert len(res.world.theirs) == 1
    assert team.perception.counters["wrong_type"] == 0


def test_tuples_and_plain_packets_mix():
    team = Team(BLUE, FIELD)
    for k, out in enumerate(frames(4)):
        res = team.step(as_received(out) if k % 2 else list(out.vision))
    assert {r.robot_id for r in res.world.ours} == set(POSES)


def test_without_a_configured_latency_perception_measures_it():
    team = Team(BLUE, FIELD, config=TeamConfig(vision_latency=None))
    assert team.perception.config.latency_source == "observed"
    for out in frames():
        team.step(as_received(out))
    assert team.perception.observed_latency == pytest.approx(DELAY, abs=1e-6)
    assert team.perception.vision_latency == pytest.approx(DELAY, abs=1e-6)


def test_a_configured_latency_is_used_as_given():
    team = Team(BLUE, FIELD, config=TeamConfig(vision_latency=0.03))
    assert team.perception.config.latency_source == "configured"
    for out in frames():
        team.step(as_received(out))
    assert team.perception.observed_latency == pytest.approx(DELAY, abs=1e-6)  # measured ...
    assert team.perception.vision_latency == pytest.approx(0.03)  # ... but not used
