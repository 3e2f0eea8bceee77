"""Emulated SSL-Vision: per camera and frame an SSL_DetectionFrame, as the real system sends it.

Each camera sees the part of the field nearer to it than to the others, plus an overlap band.
The ball is hidden from a camera when a robot stands in its line of sight; a ball in the air is
reported where that camera's ray through it meets the ground, as SSL-Vision (which assumes the
ball lies on the carpet) reports it. Noise and missed detections follow the realism preset.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.proto import ssl_vision_wrapper_pb2 as wrapper_pb2
from smallsize.sim.realism import Realism
from smallsize.sim.truth import BLUE, YELLOW

_MM = 1000.0
_IMAGE_W, _IMAGE_H = 780, 580
_PIXELS_PER_M = 100.0
_NO_BALL = np.zeros((0, 2))


@dataclass(frozen=True)
class CameraView:
    """What one camera captured in one frame, before it is encoded."""

    camera_id: int
    ball_xy: np.ndarray  # (k, 2) reported ball positions (ground projections)
    robot_team: np.ndarray  # (m,)
    robot_id: np.ndarray
    robot_xy: np.ndarray  # (m, 2)
    robot_heading: np.ndarray


def ground_projection(cam: np.ndarray, ball: np.ndarray, ball_radius: float) -> np.ndarray:
    """Where the ray from the camera through the ball centre meets the plane z = ball radius."""
    height = cam[2] - ball[2]
    if height <= 1e-6:
        return ball[:2].copy()
    scale = (cam[2] - ball_radius) / height
    return cam[:2] + (ball[:2] - cam[:2]) * scale


def occluded(
    cams: np.ndarray, ball: np.ndarray, robots_xy: np.ndarray, radius: float, height: float
) -> np.ndarray:
    """For each camera (rows of cams), whether a robot's cylinder blocks its view of the ball."""
    cams = np.atleast_2d(cams)
    if len(robots_xy) == 0:
        return np.zeros(len(cams), bool)
    d = ball[:2] - cams[:, :2]  # (c, 2)
    f = cams[:, None, :2] - robots_xy[None, :, :]  # (c, n, 2)
    a = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)[:, None]
    b = 2.0 * np.einsum("cnj,cj->cn", f, d)
    c = np.einsum("cnj,cnj->cn", f, f) - radius * radius
    disc = b * b - 4 * a * c
    hit = disc > 0
    if not hit.any():
        return np.zeros(len(cams), bool)
    sq = np.sqrt(np.where(hit, disc, 0.0))
    t1 = (-b - sq) / (2 * a)
    t2 = (-b + sq) / (2 * a)
    # The ray is lowest where it leaves the cylinder (nearest the ball): check its height there.
    # A robot the ball touches leaves t_exit at ~1 and does not count.
    t_exit = np.minimum(t2, 1.0)
    z_exit = cams[:, 2:3] + (ball[2] - cams[:, 2:3]) * t_exit
    blocked = hit & (t1 < 1.0) & (t2 > 0.0) & (z_exit < height) & (t_exit < 1.0 - 2e-3)
    return blocked.any(axis=1)


class VisionEmulator:
    """Turns exact states into camera packets, with noise, losses and latency."""

    def __init__(
        self,
        field: FieldGeometry,
        realism: Realism,
        rng: np.random.Generator,
        frame_dt: float,
        robot_radius: float = 0.09,
        robot_height: float = 0.15,
        geometry_every: int = 60,
        ball_radius: float = 0.0215,
    ) -> None:
        if not field.cameras:
            raise ValueError("the field geometry has no cameras to emulate")
        self.field = field
        self.realism = realism
        self.rng = rng
        self.cam_ids = np.array([c.camera_id for c in field.cameras])
        self.cam_pos = np.array([c.position for c in field.cameras], float)
        self._cam_row = {int(c): k for k, c in enumerate(self.cam_ids)}
        self.robot_radius, self.robot_height = robot_radius, robot_height
        self.ball_radius = ball_radius
        self.frame_dt = frame_dt
        self.geometry_every = geometry_every
        self.frame_number = 0
        self._pending: deque[tuple[float, bytes | wrapper_pb2.SSL_WrapperPacket]] = deque()
        self._geometry = field.to_ssl()

    def _visible(self, xy: np.ndarray) -> np.ndarray:
        """(k, cams) bool: which cameras see each point."""
        dist = np.linalg.norm(xy[:, None, :] - self.cam_pos[None, :, :2], axis=2)
        return dist <= dist.min(axis=1, keepdims=True) + self.realism.camera_overlap

    def capture(
        self,
        t: float,
        ball_pos: np.ndarray,
        ball_present: bool,
        robot_team: np.ndarray,
        robot_id: np.ndarray,
        robot_xy: np.ndarray,
        robot_heading: np.ndarray,
    ) -> list[CameraView]:
        """Every camera's view of the exact state at time t."""
        r = self.realism
        rng = self.rng
        n_cam = len(self.cam_ids)
        n = len(robot_xy)
        robot_vis = self._visible(robot_xy) if n else np.zeros((0, n_cam), bool)
        if r.robot_missing_prob > 0 and n:
            robot_vis &= rng.random(robot_vis.shape) >= r.robot_missing_prob
        ball_vis = np.zeros(n_cam, bool)
        if ball_present:
            ball_vis = self._visible(ball_pos[None, :2])[0]
            if r.ball_missing_prob > 0:
                ball_vis &= rng.random(n_cam) >= r.ball_missing_prob
        if ball_vis.any():
            ball_vis &= ~occluded(
                self.cam_pos, ball_pos, robot_xy, self.robot_radius, self.robot_height
            )
        # Each camera measures independently: one noise draw per camera and object.
        xy = np.broadcast_to(robot_xy, (n_cam, n, 2))
        heading = np.broadcast_to(robot_heading, (n_cam, n))
        if n and r.robot_pos_sigma > 0:
            xy = xy + rng.normal(0.0, r.robot_pos_sigma, (n_cam, n, 2))
        if n and r.robot_angle_sigma > 0:
            heading = heading + rng.normal(0.0, r.robot_angle_sigma, (n_cam, n))
        ball_xy = np.zeros((n_cam, 2))
        for k in np.flatnonzero(ball_vis):
            ball_xy[k] = ground_projection(self.cam_pos[k], ball_pos, self.ball_radius)
        if r.ball_pos_sigma > 0:
            ball_xy += rng.normal(0.0, r.ball_pos_sigma, (n_cam, 2))
        views = []
        for k in range(n_cam):
            rows = robot_vis[:, k]
            views.append(
                CameraView(
                    int(self.cam_ids[k]),
                    ball_xy[k : k + 1] if ball_vis[k] else _NO_BALL,
                    robot_team[rows],
                    robot_id[rows],
                    xy[k][rows],
                    heading[k][rows],
                )
            )
        return views

    def encode(
        self,
        view: CameraView,
        t_capture: float,
        frame_number: int,
    ) -> wrapper_pb2.SSL_WrapperPacket:
        """The wrapper packet SSL-Vision would send for this view (mm, rad)."""
        pkt = wrapper_pb2.SSL_WrapperPacket()
        pkt.source = wrapper_pb2.SSL_SOURCE_OTHER
        det = pkt.detection
        det.frame_number = frame_number
        det.t_capture = t_capture
        det.t_sent = t_capture + self.realism.vision_processing
        det.camera_id = view.camera_id
        cam = self.cam_pos[self._cam_row[view.camera_id]]
        # Plain Python floats: protobuf setters are much slower with numpy scalars.
        if len(view.ball_xy):
            bx, by = view.ball_xy[:, 0], view.ball_xy[:, 1]
            bpx, bpy = self._pixels(cam, bx, by)
            for x, y, px, py in zip(
                (bx * _MM).tolist(), (by * _MM).tolist(), bpx, bpy, strict=True
            ):
                det.balls.add(confidence=1.0, area=80, x=x, y=y, pixel_x=px, pixel_y=py)
        if len(view.robot_id):
            rx, ry = view.robot_xy[:, 0], view.robot_xy[:, 1]
            px, py = self._pixels(cam, rx, ry)
            a = view.robot_heading
            a = np.arctan2(np.sin(a), np.cos(a)).tolist()
            height = self.robot_height * _MM
            yellow_add, blue_add = det.robots_yellow.add, det.robots_blue.add
            for team, rid, x, y, o, u, v in zip(
                view.robot_team.tolist(),
                view.robot_id.tolist(),
                (rx * _MM).tolist(),
                (ry * _MM).tolist(),
                a,
                px,
                py,
                strict=True,
            ):
                (yellow_add if team == YELLOW else blue_add)(
                    confidence=1.0,
                    robot_id=rid,
                    x=x,
                    y=y,
                    orientation=o,
                    pixel_x=u,
                    pixel_y=v,
                    height=height,
                )
        return pkt

    def _pixels(self, cam: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple[list, list]:
        # A plausible pixel position for a camera looking straight down (not a calibrated model).
        return (
            (_IMAGE_W / 2 + (x - cam[0]) * _PIXELS_PER_M).tolist(),
            (_IMAGE_H / 2 - (y - cam[1]) * _PIXELS_PER_M).tolist(),
        )

    def frame(
        self, t: float, ball_pos, ball_present, robot_team, robot_id, robot_xy, robot_heading
    ) -> list[wrapper_pb2.SSL_WrapperPacket]:
        """Capture at t, queue with latency, return the packets due at t (capture order)."""
        self.frame_number += 1
        for view in self.capture(
            t, ball_pos, ball_present, robot_team, robot_id, robot_xy, robot_heading
        ):
            self._pending.append(
                (t + self.realism.vision_latency, self.encode(view, t, self.frame_number))
            )
        if self.frame_number % self.geometry_every == 1:
            geo = wrapper_pb2.SSL_WrapperPacket()
            geo.geometry.CopyFrom(self._geometry)
            geo.source = wrapper_pb2.SSL_SOURCE_OTHER
            self._pending.append((t + self.realism.vision_latency, geo))
        due = []
        while self._pending and self._pending[0][0] <= t + 1e-9:
            due.append(self._pending.popleft()[1])
        return due


__all__ = ["BLUE", "YELLOW", "CameraView", "VisionEmulator", "ground_projection", "occluded"]
