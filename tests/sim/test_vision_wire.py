"""The wire-format detection encoder gives the packets the protobuf API builds."""

import numpy as np
import pytest

from smallsize.proto import ssl_vision_wrapper_pb2 as wrapper_pb2
from smallsize.sim.truth import BLUE, YELLOW
from smallsize.sim.vision_wire import encode_detections


def _reference(cam_id, frame_number, t_capture, t_sent, robots, seen, team, rid, ball, ball_seen):
    """The packet built field by field, as SSL-Vision's own code does."""
    pkt = wrapper_pb2.SSL_WrapperPacket()
    pkt.source = wrapper_pb2.SSL_SOURCE_OTHER
    det = pkt.detection
    det.frame_number = frame_number
    det.t_capture = t_capture
    det.t_sent = t_sent
    det.camera_id = cam_id
    if ball_seen:
        x, y, px, py = ball.tolist()
        det.balls.add(confidence=1.0, area=80, x=x, y=y, pixel_x=px, pixel_y=py)
    for i in np.flatnonzero(seen):
        x, y, o, px, py = robots[i].tolist()
        group = det.robots_yellow if team[i] == YELLOW else det.robots_blue
        group.add(
            confidence=1.0,
            robot_id=int(rid[i]),
            x=x,
            y=y,
            orientation=o,
            pixel_x=px,
            pixel_y=py,
            height=150.0,
        )
    return pkt


@pytest.mark.parametrize("seed", range(6))
def test_bytes_equal_the_protobuf_api(seed):
    rng = np.random.default_rng(seed)
    n_cam, n = int(rng.integers(1, 9)), int(rng.integers(0, 33))
    cam_ids = rng.permutation(200)[:n_cam].astype(np.int64)
    robots = rng.normal(0.0, 3000.0, (n_cam, n, 5))
    robots[..., 2] = rng.uniform(-np.pi, np.pi, (n_cam, n))
    if n:
        robots[0, 0] = 0.0  # zeros are written too (proto2 fields set explicitly)
    seen = rng.random((n_cam, n)) < 0.6
    team = rng.choice([YELLOW, BLUE], n).astype(np.int64)
    rid = rng.integers(0, 16, n).astype(np.int64)
    balls = rng.normal(0.0, 3000.0, (n_cam, 4))
    ball_seen = rng.random(n_cam) < 0.7
    frame_number = int(rng.integers(0, 2**32))
    t = float(rng.uniform(0, 1e5))
    buf, ends = encode_detections(
        cam_ids, frame_number, t, t + 0.01, robots, seen, team, rid, balls, ball_seen, 150.0
    )
    data, start = buf.tobytes(), 0
    for k, end in enumerate(ends.tolist()):
        want = _reference(
            int(cam_ids[k]),
            frame_number,
            t,
            t + 0.01,
            robots[k],
            seen[k],
            team,
            rid,
            balls[k],
            bool(ball_seen[k]),
        )
        got = data[start:end]
        assert got == want.SerializeToString()
        assert wrapper_pb2.SSL_WrapperPacket.FromString(got) == want
        start = end
    assert start == len(data)
