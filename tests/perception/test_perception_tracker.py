"""TrackerWrapperPacket output and sending it on UDP."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from perception_packets import FRAME, packet

from smallsize.io.udp import UdpReceiver, protobuf_decoder
from smallsize.perception import BLUE, Perception
from smallsize.perception.tracker import TrackerSender
from smallsize.proto import ssl_gc_common_pb2 as common_pb2
from smallsize.proto import ssl_vision_detection_tracked_pb2 as tracked_pb2
from smallsize.proto.ssl_vision_wrapper_tracked_pb2 import TrackerWrapperPacket


def tracked(n=20):
    per = Perception(BLUE, defend_positive_x=True)  # normalization must not leak into it
    for k in range(n):
        t = 5.0 + k * FRAME
        per.process(
            packet(
                0,
                t,
                balls=[(0.5 + 0.01 * k, -0.2)],
                blue=[(3, 1.0, 2.0, 0.5)],
                yellow=[(7, -1.0 + 0.02 * k, 0.0, math.pi)],
            )
        )
    return per


def test_the_tracker_packet_is_the_vision_frame_state_at_the_capture_time():
    per = tracked()
    pkt = per.tracker_packet()
    assert pkt.uuid == per.uuid and pkt.source_name == "smallsize"
    f = pkt.tracked_frame
    assert f.timestamp == pytest.approx(5.0 + 19 * FRAME)
    assert f.frame_number == per.frame_number
    assert list(f.capabilities) == [
        tracked_pb2.CAPABILITY_DETECT_FLYING_BALLS,
        tracked_pb2.CAPABILITY_DETECT_MULTIPLE_BALLS,
        tracked_pb2.CAPABILITY_DETECT_KICKED_BALLS,
    ]
    robots = {(r.robot_id.team, r.robot_id.id): r for r in f.robots}
    assert set(robots) == {(common_pb2.BLUE, 3), (common_pb2.YELLOW, 7)}
    blue = robots[(common_pb2.BLUE, 3)]
    assert (blue.pos.x, blue.pos.y) == pytest.approx((1.0, 2.0), abs=1e-3)  # not flipped
    assert blue.orientation == pytest.approx(0.5, abs=1e-3)
    yellow = robots[(common_pb2.YELLOW, 7)]
    assert yellow.vel.x == pytest.approx(1.2, abs=0.1)
    assert 0.9 < yellow.visibility <= 1.0
    ball = f.balls[0]
    assert (ball.pos.x, ball.pos.y) == pytest.approx((0.69, -0.2), abs=2e-3)
    assert ball.pos.z == pytest.approx(per.field.ball_radius)
    assert ball.vel.x == pytest.approx(0.6, abs=0.1)
    assert not f.HasField("kicked_ball")
    # the same state as the world at the capture time, turned back into the vision frame
    w = per.world_at_capture()
    assert np.allclose(-w.our_robot(3).pos, (blue.pos.x, blue.pos.y), atol=1e-6)
    assert TrackerWrapperPacket.FromString(pkt.SerializeToString()) == pkt


def test_a_detected_kick_is_in_kicked_ball():
    per = Perception(BLUE)
    for k in range(30):
        per.process(packet(0, k * FRAME, balls=[(0.1035, 0.0)], blue=[(2, 0.0, 0.0, 0.0)]))
    slide = -per.field.ball_model.acc_slide
    for k in range(30, 40):  # kicked at 4 m/s along +x at the end of frame 29, sliding
        tau = (k - 29) * FRAME
        x = 0.1035 + 4.0 * tau - 0.5 * slide * tau * tau
        per.process(packet(0, k * FRAME, balls=[(x, 0.0)], blue=[(2, 0.0, 0.0, 0.0)]))
    kb = per.tracker_packet().tracked_frame.kicked_ball
    assert kb.robot_id.id == 2 and kb.robot_id.team == common_pb2.BLUE
    assert kb.vel.x == pytest.approx(4.0, abs=0.2) and abs(kb.vel.y) < 0.1 and kb.vel.z == 0
    assert kb.pos.x == pytest.approx(0.1035, abs=0.02)
    assert 29 * FRAME - 0.02 <= kb.start_timestamp <= 30 * FRAME
    assert kb.stop_timestamp > kb.start_timestamp + 1.0
    assert kb.stop_pos.x > 5.0


def test_the_sender_puts_tracker_packets_on_udp():
    per = tracked()
    with UdpReceiver("127.0.0.1", 0, decoder=protobuf_decoder(TrackerWrapperPacket)) as rx:
        with TrackerSender("127.0.0.1", rx.port) as tx:
            assert tx.send(per)
            assert tx.sent == 1
        got = []
        for _ in range(100):
            got += rx.drain()
            if got:
                break
            time.sleep(0.01)
    assert len(got) == 1
    assert got[0][0] == per.tracker_packet()


def test_a_send_the_kernel_refuses_is_counted_not_raised(monkeypatch):
    per = tracked(3)
    with TrackerSender("127.0.0.1", 9) as tx:

        def refuse(_):
            raise OSError("no route")

        monkeypatch.setattr(tx._udp, "send", refuse)
        assert tx.send(per) is False
        assert tx.errors == 1
