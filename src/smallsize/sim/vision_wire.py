"""SSL_WrapperPacket detection frames written straight in protobuf wire format, with numba.

Building the packets field by field through the protobuf API costs about 10 µs per camera;
writing the bytes here and parsing them (`SSL_WrapperPacket.FromString`, in C) gives the same
messages for a fraction of that. The bytes are what `SerializeToString` gives for the message
built field by field (fields in number order, floats rounded to float32 as protobuf does), which
tests/sim/test_vision_wire.py checks against the protobuf API.
"""

from __future__ import annotations

import numba
import numpy as np

from smallsize.sim.truth import YELLOW

# Tags: (field number << 3) | wire type (0 varint, 1 fixed64, 2 length-delimited, 5 fixed32).
_WRAPPER_DETECTION, _WRAPPER_SOURCE = 0x0A, 0x18
_FRAME_NUMBER, _T_CAPTURE, _T_SENT, _CAMERA_ID = 0x08, 0x11, 0x19, 0x20
_BALLS, _ROBOTS_YELLOW, _ROBOTS_BLUE = 0x2A, 0x32, 0x3A
# SSL_DetectionBall / SSL_DetectionRobot fields 1..8.
_F1, _F2, _F3, _F4, _F5, _F6, _F7, _F8 = 0x0D, 0x10, 0x1D, 0x25, 0x2D, 0x35, 0x3D, 0x45
_BALL_AREA = 80
_SOURCE_OTHER = 1  # SSL_Source.SSL_SOURCE_OTHER


@numba.njit(cache=True)
def _varint_size(v):
    n = 1
    while v >= 0x80:
        v >>= 7
        n += 1
    return n


@numba.njit(cache=True)
def _put_varint(buf, at, v):
    while v >= 0x80:
        buf[at] = (v & 0x7F) | 0x80
        v >>= 7
        at += 1
    buf[at] = v
    return at + 1


@numba.njit(cache=True)
def _put_f32(buf, at, tag, x, scratch32):
    buf[at] = tag
    scratch32[0] = x  # rounds to float32 as the protobuf setter does
    raw = scratch32.view(np.uint8)
    for k in range(4):
        buf[at + 1 + k] = raw[k]
    return at + 5


@numba.njit(cache=True)
def _put_f64(buf, at, tag, x, scratch64):
    buf[at] = tag
    scratch64[0] = x
    raw = scratch64.view(np.uint8)
    for k in range(8):
        buf[at + 1 + k] = raw[k]
    return at + 9


@numba.njit(cache=True)
def _robot_size(rid):
    # confidence, robot_id, x, y, orientation, pixel_x, pixel_y, height
    return 5 + 1 + _varint_size(rid) + 6 * 5


_BALL_SIZE = 5 + 2 + 4 * 5  # confidence, area (80: one byte), x, y, pixel_x, pixel_y


@numba.njit(cache=True)
def encode_detections(
    cam_ids,
    frame_number,
    t_capture,
    t_sent,
    robots,
    seen,
    robot_team,
    robot_id,
    balls,
    ball_seen,
    height,
):
    """Every camera's SSL_WrapperPacket (detection frame, source OTHER), back to back.

    robots (cams, n, 5) x_mm, y_mm, orientation, pixel_x, pixel_y with seen (cams, n);
    balls (cams, 4) x_mm, y_mm, pixel_x, pixel_y with ball_seen (cams,). Robots are listed in
    row order, yellow and blue apart. Returns (bytes as uint8, end offset of each packet).
    """
    n_cam, n = seen.shape[0], seen.shape[1]
    # Sizes first: each length prefix must be known before its content is written.
    frame_size = np.zeros(n_cam, np.int64)
    yellow_size = np.zeros(n_cam, np.int64)
    blue_size = np.zeros(n_cam, np.int64)
    total = 0
    for k in range(n_cam):
        for i in range(n):
            if seen[k, i]:
                s = _robot_size(robot_id[i])
                s += 1 + _varint_size(s)
                if robot_team[i] == YELLOW:
                    yellow_size[k] += s
                else:
                    blue_size[k] += s
        size = 1 + _varint_size(frame_number) + 9 + 9 + 1 + _varint_size(cam_ids[k])
        if ball_seen[k]:
            size += 2 + _BALL_SIZE
        size += yellow_size[k] + blue_size[k]
        frame_size[k] = size
        total += 1 + _varint_size(size) + size + 2
    buf = np.empty(total, np.uint8)
    ends = np.empty(n_cam, np.int64)
    s32 = np.empty(1, np.float32)
    s64 = np.empty(1, np.float64)
    at = 0
    for k in range(n_cam):
        buf[at] = _WRAPPER_DETECTION
        at = _put_varint(buf, at + 1, frame_size[k])
        buf[at] = _FRAME_NUMBER
        at = _put_varint(buf, at + 1, frame_number)
        at = _put_f64(buf, at, _T_CAPTURE, t_capture, s64)
        at = _put_f64(buf, at, _T_SENT, t_sent, s64)
        buf[at] = _CAMERA_ID
        at = _put_varint(buf, at + 1, cam_ids[k])
        if ball_seen[k]:
            buf[at] = _BALLS
            buf[at + 1] = _BALL_SIZE
            at = _put_f32(buf, at + 2, _F1, 1.0, s32)
            buf[at] = _F2
            buf[at + 1] = _BALL_AREA
            at = _put_f32(buf, at + 2, _F3, balls[k, 0], s32)
            at = _put_f32(buf, at, _F4, balls[k, 1], s32)
            at = _put_f32(buf, at, _F6, balls[k, 2], s32)
            at = _put_f32(buf, at, _F7, balls[k, 3], s32)
        for yellow in (True, False):
            for i in range(n):
                if not seen[k, i] or (robot_team[i] == YELLOW) != yellow:
                    continue
                buf[at] = _ROBOTS_YELLOW if yellow else _ROBOTS_BLUE
                at = _put_varint(buf, at + 1, _robot_size(robot_id[i]))
                at = _put_f32(buf, at, _F1, 1.0, s32)
                buf[at] = _F2
                at = _put_varint(buf, at + 1, robot_id[i])
                at = _put_f32(buf, at, _F3, robots[k, i, 0], s32)
                at = _put_f32(buf, at, _F4, robots[k, i, 1], s32)
                at = _put_f32(buf, at, _F5, robots[k, i, 2], s32)
                at = _put_f32(buf, at, _F6, robots[k, i, 3], s32)
                at = _put_f32(buf, at, _F7, robots[k, i, 4], s32)
                at = _put_f32(buf, at, _F8, height, s32)
        buf[at] = _WRAPPER_SOURCE
        buf[at + 1] = _SOURCE_OTHER
        at += 2
        ends[k] = at
    return buf, ends


__all__ = ["encode_detections"]
