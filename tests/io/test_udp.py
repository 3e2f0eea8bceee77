"""UDP over loopback: unicast and multicast delivery, garbage counted and skipped, no blocking.

Multicast runs on the loopback interface (join on 127.0.0.1, IP_MULTICAST_IF 127.0.0.1), which
needs no route or privilege. Ports are chosen by the kernel (bind port 0), so parallel runs
do not clash; further receivers on a group then join that same port.
"""

from __future__ import annotations

import logging
import select
import sys
import time

import pytest

from smallsize.io import ports
from smallsize.io.udp import UdpReceiver, UdpSender, is_multicast, protobuf_decoder
from smallsize.proto.ssl_gc_referee_message_pb2 import Referee
from smallsize.proto.ssl_vision_wrapper_pb2 import SSL_WrapperPacket

GROUP = ports.VISION_GROUP  # 224.5.23.2
LOOPBACK = "127.0.0.1"
decode_wrapper = protobuf_decoder(SSL_WrapperPacket)


def packet(frame_number: int) -> SSL_WrapperPacket:
    msg = SSL_WrapperPacket()
    det = msg.detection
    det.frame_number, det.t_capture, det.t_sent, det.camera_id = frame_number, 1.0, 1.0, 0
    robot = det.robots_blue.add(confidence=1.0, x=100.0, y=-50.0, pixel_x=0.0, pixel_y=0.0)
    robot.robot_id = 3
    return msg


def drain_until(rx: UdpReceiver, n: int, timeout: float = 2.0) -> list:
    """Collect at least n packets (loopback delivery is near-instant but not synchronous)."""
    got: list = []
    deadline = time.monotonic() + timeout
    while len(got) < n and time.monotonic() < deadline:
        select.select([rx], [], [], 0.05)
        got.extend(rx.drain())
    return got


def test_unicast_packets_arrive_decoded_and_garbage_is_counted() -> None:
    with (
        UdpReceiver(LOOPBACK, 0, decoder=decode_wrapper) as rx,
        UdpSender(LOOPBACK, rx.port) as tx,
    ):
        assert not rx.multicast
        for i in range(10):
            tx.send(packet(i))
            tx.send(b"\xff\xff\xff\xff")  # not protobuf
        tx.send(b"")  # empty datagram: parses as an empty message, still rejected
        tx.send(Referee(command_counter=1).SerializePartialToString())  # wrong message
        got = drain_until(rx, 10)
        deadline = time.monotonic() + 1.0
        while rx.received < 22 and time.monotonic() < deadline:
            got.extend(rx.drain())
        assert [msg.detection.frame_number for msg, _, _ in got] == list(range(10))
        assert rx.decode_errors == 12 and rx.received == 22
        _, sender, recv_time = got[0]
        assert sender == (LOOPBACK, tx.port)
        assert abs(recv_time - time.time()) < 5


def test_multicast_reaches_every_receiver_on_the_group() -> None:
    # items of one `with` are entered in order, so rx2 and tx can use the port rx1 got
    with (
        UdpReceiver(GROUP, 0, interface=LOOPBACK, decoder=decode_wrapper) as rx1,
        UdpReceiver(GROUP, rx1.port, interface=LOOPBACK, decoder=decode_wrapper) as rx2,
        UdpSender(GROUP, rx1.port, interface=LOOPBACK) as tx,
    ):
        assert rx1.multicast and rx2.multicast
        for i in range(5):
            tx.send(packet(i))
            tx.send(b"\x0a\x03garbage")  # a truncated sub-message
        for rx in (rx1, rx2):
            got = drain_until(rx, 5)
            assert [m.detection.frame_number for m, _, _ in got] == list(range(5))
            deadline = time.monotonic() + 1.0
            while rx.decode_errors < 5 and time.monotonic() < deadline:
                rx.drain()
            assert rx.decode_errors == 5


@pytest.mark.skipif(sys.platform == "win32", reason="Windows cannot bind the group address")
def test_multicast_receiver_ignores_other_groups_on_the_same_port() -> None:
    with (
        UdpReceiver(GROUP, 0, interface=LOOPBACK) as vision,
        UdpReceiver(ports.REFEREE_GROUP, vision.port, interface=LOOPBACK) as referee,
        UdpSender(ports.REFEREE_GROUP, vision.port, interface=LOOPBACK) as tx,
    ):
        tx.send(b"referee")
        assert [data for data, _, _ in drain_until(referee, 1)] == [b"referee"]
        time.sleep(0.05)
        assert vision.drain() == []


def test_drain_does_not_block_when_nothing_is_pending() -> None:
    with UdpReceiver(LOOPBACK, 0) as rx:
        start = time.perf_counter()
        for _ in range(100):
            assert rx.drain() == []
        assert time.perf_counter() - start < 0.1
    with UdpReceiver(GROUP, 0, interface=LOOPBACK) as rx:
        start = time.perf_counter()
        assert rx.drain() == []
        assert time.perf_counter() - start < 0.05


def test_raw_bytes_without_decoder_and_max_packets() -> None:
    with UdpReceiver(LOOPBACK, 0) as rx, UdpSender(LOOPBACK, rx.port) as tx:
        for i in range(6):
            tx.send(bytes([i]))
        first = drain_until(rx, 1)
        time.sleep(0.02)
        rest = rx.drain(max_packets=2)
        later = rx.drain()
        data = [d for d, _, _ in first + rest + later]
        assert data == [bytes([i]) for i in range(6)]
        assert len(rest) <= 2


def test_decode_errors_are_logged_at_most_once_per_interval(
    caplog: pytest.LogCaptureFixture,
) -> None:
    caplog.set_level(logging.DEBUG, logger="smallsize.io.udp")
    with UdpReceiver(LOOPBACK, 0, decoder=decode_wrapper) as rx, UdpSender(LOOPBACK, rx.port) as tx:
        for _ in range(50):
            tx.send(b"\xff")
        deadline = time.monotonic() + 1.0
        while rx.decode_errors < 50 and time.monotonic() < deadline:
            rx.drain()
        assert rx.decode_errors == 50
    lines = [r for r in caplog.records if r.name == "smallsize.io.udp"]
    assert 1 <= len(lines) <= 2 and "undecodable" in lines[0].getMessage()


def test_a_decoder_that_raises_anything_never_breaks_drain() -> None:
    def fussy(data: bytes) -> bytes:
        if data == b"bad":
            raise RuntimeError("no")
        return data

    with UdpReceiver(LOOPBACK, 0, decoder=fussy) as rx, UdpSender(LOOPBACK, rx.port) as tx:
        tx.send(b"bad")
        tx.send(b"good")
        assert [d for d, _, _ in drain_until(rx, 1)] == [b"good"]
        assert rx.decode_errors == 1


def test_close_and_fileno() -> None:
    rx = UdpReceiver(LOOPBACK, 0)
    assert rx.fileno() >= 0 and not rx.closed
    rx.close()
    assert rx.closed


def test_joining_on_a_non_local_interface_is_a_clear_error() -> None:
    with pytest.raises(OSError, match="cannot join multicast group 224.5.23.2 on interface"):
        UdpReceiver(GROUP, 0, interface="203.0.113.77")  # TEST-NET-3: not a local address


def test_default_addresses() -> None:
    assert ports.VISION == ("224.5.23.2", 10006)
    assert ports.REFEREE == ("224.5.23.1", 10003)
    assert ports.TRACKER == ("224.5.23.2", 10010)
    assert ports.GRSIM_VISION == ("224.5.23.2", 10020)
    assert (ports.GRSIM_COMMAND_PORT, ports.SIM_CONTROL_PORT) == (20011, 10300)
    assert (ports.SIM_BLUE_PORT, ports.SIM_YELLOW_PORT) == (10301, 10302)
    assert is_multicast("224.0.0.1") and is_multicast("239.255.255.255")
    assert not is_multicast("127.0.0.1") and not is_multicast("localhost")
