"""Bad and unusual input: counted and skipped, never raised into the caller's loop."""

from __future__ import annotations

import math

import numpy as np
import pytest
from perception_packets import FRAME, geometry_packet, packet

from smallsize.geom import FieldGeometry
from smallsize.perception import BLUE, YELLOW, InputConfig, Perception, PerceptionConfig
from smallsize.proto import ssl_gc_referee_message_pb2 as referee_pb2
from smallsize.proto import ssl_vision_wrapper_pb2 as wrapper_pb2


def feed(per: Perception, n: int, t0: float = 10.0, cams=(0,), **robots) -> float:
    """n frames of a standing blue 1 at (1, 1) and yellow 2 at (-1, 0) on each camera."""
    t = t0
    for k in range(n):
        t = t0 + k * FRAME
        for c in cams:
            per.process(
                packet(c, t, blue=[(1, 1.0, 1.0, 0.5)], yellow=[(2, -1.0, 0.0, 0.0)], **robots)
            )
    return t


def test_geometry_packets_set_the_field_cameras_and_ball_model():
    per = Perception(BLUE)
    g = FieldGeometry.division_b()
    per.process(geometry_packet(g))
    assert per.geometry_received
    assert per.field.field_length == pytest.approx(9.0)
    assert per.field.ball_model.acc_roll == pytest.approx(g.ball_model.acc_roll)
    assert {c.camera_id for c in per.field.cameras} == {c.camera_id for c in g.cameras}
    assert per.counters["geometry_updates"] == 1
    per.process(geometry_packet(g))  # the same again: nothing new to parse
    assert per.counters["geometry_updates"] == 1
    bad = wrapper_pb2.SSL_WrapperPacket()
    bad.geometry.field.field_length = 0
    bad.geometry.field.field_width = 0
    bad.geometry.field.goal_width = 0
    bad.geometry.field.goal_depth = 0
    bad.geometry.field.boundary_width = 0
    assert per.process(bad) is False
    assert per.counters["bad_geometry"] == 1
    assert per.field.field_length == pytest.approx(9.0)  # kept


def test_nan_and_absurd_coordinates_are_dropped_and_counted():
    per = Perception(BLUE)
    t = feed(per, 5)
    before = per.world_at_capture().our_robot(1).pos.copy()
    t += FRAME
    per.process(
        packet(
            0,
            t,
            balls=[(math.nan, 0.0), (1e6, 0.0), (0.5, 0.5)],
            blue=[(1, math.nan, 1.0), (3, 1e5, 0.0), (4, 0.3, math.inf)],
        )
    )
    c = per.counters
    assert c["ball_nonfinite"] == 1 and c["ball_out_of_bounds"] == 1
    assert c["robot_nonfinite"] == 2 and c["robot_out_of_bounds"] == 1
    w = per.world_at_capture()
    assert np.allclose(w.our_robot(1).pos, before, atol=1e-3)
    assert w.our_robot(3) is None and w.our_robot(4) is None
    assert c["internal_error"] == 0


def test_robot_id_out_of_range_or_missing_is_dropped():
    per = Perception(BLUE)
    t = feed(per, 3)
    pkt = packet(0, t + FRAME, blue=[(16, 0.0, 0.0), (99, 1.0, 0.0)])
    del pkt.detection.robots_blue[:]
    for rid in (16, 99, 2**31):
        pkt.detection.robots_blue.add(confidence=1, robot_id=rid, x=0, y=0, pixel_x=0, pixel_y=0)
    pkt.detection.robots_blue.add(confidence=1, x=500, y=0, pixel_x=0, pixel_y=0)  # no id
    per.process(pkt)
    assert per.counters["robot_id_out_of_range"] == 3
    assert per.counters["robot_missing_id"] == 1
    ids = {r.robot_id for r in per.world_at_capture().ours}
    assert ids == {1}


def test_a_robot_without_orientation_is_tracked_by_position():
    per = Perception(BLUE)
    for k in range(10):
        per.process(packet(0, k * FRAME, blue=[(5, 0.2 + 0.01 * k, 0.0, None)]))
    r = per.world_at_capture().our_robot(5)
    assert r is not None
    assert r.pos[0] == pytest.approx(0.29, abs=0.005)
    assert r.vel[0] == pytest.approx(0.6, abs=0.15)


@pytest.mark.parametrize(
    "thing",
    [
        referee_pb2.Referee(),
        b"\x08\x96\x01garbage\xff\xff",
        None,
        42,
        "vision",
        wrapper_pb2.SSL_WrapperPacket(),  # neither detection nor geometry
    ],
    ids=["referee", "bytes", "none", "int", "str", "empty"],
)
def test_wrong_things_fed_in_are_counted_not_raised(thing):
    per = Perception(BLUE)
    feed(per, 3)
    assert per.process(thing) is False
    skipped = sum(
        per.counters[k] for k in ("wrong_type", "undecodable", "empty_packet", "internal_error")
    )
    assert skipped == 1
    assert per.counters["internal_error"] == 0
    assert per.world_at_capture().our_robot(1) is not None


def test_serialized_packets_are_accepted():
    per = Perception(BLUE)
    for k in range(3):
        per.process(packet(0, k * FRAME, blue=[(1, 1.0, 1.0)]).SerializeToString())
    assert per.world_at_capture().our_robot(1) is not None


def test_packets_from_the_wrong_source_or_host_are_refused():
    cfg = PerceptionConfig(
        input=InputConfig(sources=frozenset({wrapper_pb2.SSL_SOURCE_SSL_VISION}))
    )
    per = Perception(BLUE, config=cfg)
    per.process(packet(0, 0.0, blue=[(1, 1.0, 1.0)], source=wrapper_pb2.SSL_SOURCE_GRSIM))
    per.process(packet(0, FRAME, blue=[(1, 1.0, 1.0)]))  # unset source: unknown
    assert per.counters["wrong_source"] == 2
    assert per.world_at_capture().ours == ()
    for k in range(3):
        per.process(
            packet(0, k * FRAME, blue=[(1, 1.0, 1.0)], source=wrapper_pb2.SSL_SOURCE_SSL_VISION)
        )
    assert per.world_at_capture().our_robot(1) is not None

    hosts = PerceptionConfig(input=InputConfig(hosts=frozenset({"10.0.0.7"})))
    per = Perception(BLUE, config=hosts)
    per.process(packet(0, 0.0, blue=[(1, 1.0, 1.0)]), sender=("10.0.0.8", 10006))
    per.process(packet(0, FRAME, blue=[(1, 1.0, 1.0)]))  # sender unknown
    assert per.counters["wrong_host"] == 2
    per.process(packet(0, 2 * FRAME, blue=[(1, 1.0, 1.0)]), sender=("10.0.0.7", 10006))
    assert per.counters["detection_frames"] == 1


def test_another_clock_is_dropped_until_it_persists_then_tracking_restarts():
    per = Perception(BLUE)
    t = feed(per, 10, t0=100.0)
    # a second source on Unix time, interleaved: dropped
    for k in range(5):
        per.process(packet(0, 1.7e9 + k * FRAME, blue=[(1, 3.0, 3.0)]))
        t += FRAME
        per.process(packet(0, t, blue=[(1, 1.0, 1.0, 0.5)]))
    assert per.counters["clock_jump"] == 5
    assert per.world_at_capture().our_robot(1).pos[0] == pytest.approx(1.0, abs=0.01)
    # the vision restarts on a new clock and stays there: after a while it is followed
    n = per.config.input.clock_reset_packets
    for k in range(n + 5):
        per.process(packet(0, 5.0 + k * FRAME, blue=[(1, 2.0, 2.0)]))
    assert per.counters["clock_reset"] == 1
    assert per.t_capture == pytest.approx(5.0 + (n + 4) * FRAME)
    assert per.world_at_capture().our_robot(1).pos[0] == pytest.approx(2.0, abs=0.01)


def test_late_duplicate_and_out_of_order_packets():
    per = Perception(BLUE)
    t = feed(per, 10, cams=(0, 1))
    per.process(packet(1, t - 0.5, blue=[(1, 5.0, 5.0)]))  # far too late
    assert per.counters["late_packet"] == 1
    dup = packet(0, t, blue=[(1, 1.0, 1.0, 0.5)])
    per.process(dup)
    assert per.counters["duplicate_packet"] == 1
    # a packet a frame late (camera 1 behind camera 0) is still used
    per.process(packet(0, t + 2 * FRAME, blue=[(1, 1.0, 1.0, 0.5)]))
    per.process(packet(1, t + FRAME, blue=[(1, 1.0, 1.0, 0.5)]))
    assert per.counters["out_of_order"] == 0  # camera 1's own order is fine
    per.process(packet(1, t + 2 * FRAME, blue=[(1, 1.0, 1.0, 0.5)]))
    per.process(packet(1, t + 1.5 * FRAME, frame=999, blue=[(1, 1.0, 1.0, 0.5)]))
    assert per.counters["out_of_order"] == 1
    r = per.world_at_capture().our_robot(1)
    assert np.allclose(r.pos, (1.0, 1.0), atol=2e-3)
    assert np.linalg.norm(r.vel) < 0.05


def test_a_camera_that_stops_sending_is_reported_and_its_robots_coast_then_go():
    per = Perception(BLUE)
    t = 0.0
    for k in range(30):
        t = k * FRAME
        per.process(packet(0, t, blue=[(1, 1.0, 1.0)], yellow=[(2, 0.5, 0.0)]))
        per.process(packet(1, t, blue=[(3, -1.0, -1.0)], yellow=[(2, 0.5, 0.0)]))
    # camera 1 goes silent
    lost_at = None
    for k in range(30, 120):
        t = k * FRAME
        per.process(packet(0, t, blue=[(1, 1.0, 1.0)], yellow=[(2, 0.5, 0.0)]))
        w = per.world_at_capture()
        r3 = w.our_robot(3)
        if r3 is not None and k > 35:
            assert not r3.visible  # coasting
            assert np.allclose(r3.pos, (-1.0, -1.0), atol=0.01)
        if per.counters["camera_lost"] and lost_at is None:
            lost_at = t
    assert per.counters["camera_lost"] == 1
    assert lost_at == pytest.approx(29 * FRAME + 0.25, abs=2 * FRAME)
    assert per.cameras[1].lost
    w = per.world_at_capture()
    assert w.our_robot(3) is None  # dropped after drop_after
    assert w.our_robot(1).visible and w.their_robot(2).visible  # seen by camera 0
    # frames keep closing with one camera
    n = per.frame_number
    per.process(packet(0, t + FRAME, blue=[(1, 1.0, 1.0)]))
    assert per.frame_number == n + 1
    per.process(packet(1, t + FRAME, blue=[(3, -1.0, -1.0)]))
    assert per.counters["camera_recovered"] == 1


def test_an_internal_error_is_counted_and_the_loop_goes_on(monkeypatch):
    per = Perception(BLUE)
    t = feed(per, 3)

    def boom(*a, **k):
        raise RuntimeError("bug")

    monkeypatch.setattr(per.robots, "update", boom)
    assert per.process(packet(0, t + FRAME, blue=[(1, 1.0, 1.0)])) is False
    assert per.counters["internal_error"] == 1
    monkeypatch.undo()
    per.process(packet(0, t + 2 * FRAME, blue=[(1, 1.0, 1.0)]))
    assert per.world_at_capture().our_robot(1) is not None


def test_bad_commands_are_counted():
    from smallsize.world.command import RobotCommand

    per = Perception(YELLOW)
    feed(per, 3)
    per.record_command(RobotCommand(1, forward=math.nan))
    per.record_command(RobotCommand(40, forward=1.0))
    per.record_command("not a command")
    assert per.counters["bad_command"] == 3
    per.record_command(RobotCommand(2, forward=1.0))
    assert per.robots.has_commands(per.robots.row(YELLOW, 2))


def test_observed_latency_needs_receive_times_on_the_vision_clock():
    per = Perception(BLUE)
    for k in range(20):
        t = k * FRAME
        per.process(packet(0, t, blue=[(1, 1.0, 1.0)]), recv_time=t + 0.05)
    assert per.observed_latency == pytest.approx(0.05)
    unix = Perception(BLUE)
    for k in range(20):  # receive times on another clock: nothing to say
        unix.process(packet(0, k * FRAME, blue=[(1, 1.0, 1.0)]), recv_time=1.7e9 + k * FRAME)
    assert unix.observed_latency is None


def test_an_observed_latency_predicts_the_world_when_asked_to():
    per = Perception(BLUE, vision_latency=0.03, latency_source="observed")
    assert per.vision_latency == 0.03  # nothing observed yet: the configured figure
    rng = np.random.default_rng(0)
    for k in range(200):
        t = k * FRAME
        pkt = packet(0, t, blue=[(1, 1.0, 1.0)])
        pkt.detection.t_sent = t + 0.01
        # mostly 40 ms, now and then a packet held up by the scheduler: the median holds
        late = 0.3 if k % 25 == 0 else 0.0
        per.process(pkt, recv_time=t + 0.04 + rng.uniform(0.0, 0.002) + late)
    assert per.observed_latency == pytest.approx(0.041, abs=0.002)
    assert per.processing_latency == pytest.approx(0.01, abs=1e-6)
    assert per.vision_latency == per.observed_latency
    assert per.world().t == pytest.approx(per.t_capture + per.vision_latency + 0.01)
    # receive times on another clock: the vision system's own send delay plus the network's
    other = Perception(BLUE, latency_source="observed")
    for k in range(20):
        pkt = packet(0, k * FRAME, blue=[(1, 1.0, 1.0)])
        pkt.detection.t_sent = k * FRAME + 0.01
        other.process(pkt, recv_time=1.7e9 + k * FRAME)
    assert other.observed_latency is None
    assert other.vision_latency == pytest.approx(0.01 + other.config.network_latency)
    # the configured figure unless told otherwise
    assert Perception(BLUE, vision_latency=0.03).vision_latency == 0.03
    with pytest.raises(ValueError, match="latency_source"):
        Perception(BLUE, latency_source="guess")


def test_parameters_can_be_overridden_by_name():
    cfg = PerceptionConfig.from_dict(
        {"vision_latency": 0.03, "robot": {"gate_min": 0.2}, "input": {"sources": [2]}}
    )
    assert cfg.vision_latency == 0.03 and cfg.robot.gate_min == 0.2
    assert cfg.input.sources == frozenset({2})
    assert cfg.ball == PerceptionConfig().ball
    with pytest.raises(ValueError, match="robot.*gate_minimum"):
        PerceptionConfig.from_dict({"robot": {"gate_minimum": 1}})
