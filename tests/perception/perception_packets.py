"""Building SSL_WrapperPackets by hand (SI units in, SSL-Vision millimetres out)."""

from __future__ import annotations

from collections.abc import Iterable

from smallsize.geom import FieldGeometry
from smallsize.proto import ssl_vision_wrapper_pb2 as wrapper_pb2

FIELD = FieldGeometry.division_a()
FRAME = 1.0 / 60.0


def packet(
    cam: int,
    t: float,
    frame: int | None = None,
    balls: Iterable[tuple[float, float]] = (),
    yellow: Iterable[tuple] = (),
    blue: Iterable[tuple] = (),
    source: int | None = None,
    ball_z: float | None = None,
) -> wrapper_pb2.SSL_WrapperPacket:
    """One camera's detection frame. Robots are (id, x, y[, theta]); theta None: unset."""
    pkt = wrapper_pb2.SSL_WrapperPacket()
    if source is not None:
        pkt.source = source
    det = pkt.detection
    det.frame_number = (int(round(t / FRAME)) % 2**32) if frame is None else frame
    det.t_capture = t
    det.t_sent = t
    det.camera_id = cam
    for x, y in balls:
        b = det.balls.add(confidence=0.9, x=x * 1000.0, y=y * 1000.0, pixel_x=0, pixel_y=0)
        if ball_z is not None:
            b.z = ball_z * 1000.0
    for robots, add in ((yellow, det.robots_yellow.add), (blue, det.robots_blue.add)):
        for r in robots:
            rid, x, y = r[0], r[1], r[2]
            theta = r[3] if len(r) > 3 else 0.0
            d = add(confidence=0.9, robot_id=rid, x=x * 1000.0, y=y * 1000.0, pixel_x=0, pixel_y=0)
            if theta is not None:
                d.orientation = theta
    return pkt


def geometry_packet(field: FieldGeometry = FIELD) -> wrapper_pb2.SSL_WrapperPacket:
    pkt = wrapper_pb2.SSL_WrapperPacket()
    pkt.geometry.CopyFrom(field.to_ssl())
    return pkt
