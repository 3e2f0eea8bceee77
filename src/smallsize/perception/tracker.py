"""The tracked world as a TrackerWrapperPacket (our proto), and sending it on UDP.

The tracker protocol is in the vision frame (not team-normalized), in m, m/s and s, and a frame
is the state at its capture time (`timestamp`), without latency prediction: what the filters
know. Detected kicks and chips go into `kicked_ball` while their ball is moving.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Self

import numpy as np

from smallsize.io import ports
from smallsize.io.udp import UdpSender
from smallsize.proto import ssl_gc_common_pb2 as common_pb2
from smallsize.proto import ssl_vision_detection_tracked_pb2 as tracked_pb2
from smallsize.proto import ssl_vision_wrapper_tracked_pb2 as wrapper_tracked_pb2

if TYPE_CHECKING:
    from smallsize.perception.perception import Perception

CAPABILITIES = (
    tracked_pb2.CAPABILITY_DETECT_FLYING_BALLS,
    tracked_pb2.CAPABILITY_DETECT_MULTIPLE_BALLS,
    tracked_pb2.CAPABILITY_DETECT_KICKED_BALLS,
)


def tracker_packet(perception: Perception, t: float | None = None):
    """TrackerWrapperPacket of the perception's state at t (default: the newest capture)."""
    bank = perception.robots
    t = perception.t_capture if t is None else t
    if not np.isfinite(t):
        t = 0.0
    pkt = wrapper_tracked_pb2.TrackerWrapperPacket()
    pkt.uuid = perception.uuid
    pkt.source_name = perception.name
    frame = pkt.tracked_frame
    frame.frame_number = perception.frame_number
    frame.timestamp = float(t)
    est = perception.ball.estimate(t, bank, perception.field)
    if est is not None:
        ball = frame.balls.add()
        ball.pos.x, ball.pos.y, ball.pos.z = (float(v) for v in est.pos)
        ball.vel.x, ball.vel.y, ball.vel.z = (float(v) for v in est.vel)
        ball.visibility = float(est.visibility)
        model = perception.field.ball_model
        for tr in perception.ball.candidates():
            x, y, vx, vy = tr.predicted(t, model)
            other = frame.balls.add()
            other.pos.x, other.pos.y, other.pos.z = x, y, perception.field.ball_radius
            other.vel.x, other.vel.y, other.vel.z = vx, vy, 0.0
            other.visibility = 0.0 if t - tr.last_seen > 0.1 else 0.5
    rows = bank.reported()
    if len(rows):
        pos, th, vel, om = bank.predict(rows, t)
        vis = bank.visibility[rows]
        for j, row in enumerate(rows.tolist()):
            team, rid = bank.team_id(row)
            r = frame.robots.add()
            r.robot_id.id = rid
            r.robot_id.team = common_pb2.YELLOW if team == 1 else common_pb2.BLUE
            r.pos.x, r.pos.y = float(pos[j, 0]), float(pos[j, 1])
            r.orientation = float(th[j])
            r.vel.x, r.vel.y = float(vel[j, 0]), float(vel[j, 1])
            r.vel_angular = float(om[j])
            r.visibility = float(vis[j])
    kick = perception.last_kick
    if kick is not None:
        kb = frame.kicked_ball
        kb.pos.x, kb.pos.y = float(kick.pos[0]), float(kick.pos[1])
        kb.vel.x, kb.vel.y, kb.vel.z = (float(v) for v in kick.vel)
        kb.start_timestamp = float(kick.t)
        if kick.trajectory is not None:
            kb.stop_timestamp = float(kick.trajectory.stop_time)
            stop = kick.trajectory.stop_position
            kb.stop_pos.x, kb.stop_pos.y = float(stop[0]), float(stop[1])
        if kick.robot is not None:
            team, rid = kick.robot
            kb.robot_id.id = rid
            kb.robot_id.team = common_pb2.YELLOW if team == 1 else common_pb2.BLUE
    frame.capabilities.extend(CAPABILITIES)
    return pkt


class TrackerSender:
    """Sends the tracked world as TrackerWrapperPacket datagrams (default: the SSL tracker
    group 224.5.23.2:10010).

        with TrackerSender() as tx:
            ...
            tx.send(perception)
    """

    def __init__(
        self,
        address: str = ports.TRACKER[0],
        port: int = ports.TRACKER[1],
        interface: str = "127.0.0.1",
    ) -> None:
        self._udp = UdpSender(address, port, interface=interface)
        self.sent = 0
        self.errors = 0

    def send(self, perception: Perception, t: float | None = None) -> bool:
        """Send the current frame; False (counted, never raised) when the kernel refused."""
        try:
            self._udp.send(tracker_packet(perception, t))
        except OSError:
            self.errors += 1
            return False
        self.sent += 1
        return True

    def close(self) -> None:
        self._udp.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
