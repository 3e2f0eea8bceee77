"""Emulated SSL-Vision: per camera and frame an SSL_DetectionFrame, as the real system sends it.

Each camera sees the part of the field nearer to it than to the others, plus an overlap band.
The ball is hidden from a camera when a robot stands in its line of sight; a ball in the air is
reported where that camera's ray through it meets the ground, as SSL-Vision (which assumes the
ball lies on the carpet) reports it. Noise and missed detections follow the realism preset.
"""

from __future__ import annotations

import functools
import math
from collections import deque
from dataclasses import dataclass

import numba
import numpy as np

from smallsize.geom import FieldGeometry
from smallsize.proto import ssl_vision_wrapper_pb2 as wrapper_pb2
from smallsize.sim.realism import Realism
from smallsize.sim.vision_wire import encode_detections

_IMAGE_W, _IMAGE_H = 780, 580
_PIXELS_PER_M = 100.0
_NO_BALL = np.zeros((0, 4))


@functools.lru_cache(maxsize=None, typed=True)  # typed: True and 1.0 apart
def _constant(shape: tuple[int, ...], value: bool | float) -> np.ndarray:
    """A read-only array of one value: no noise, or nothing missed, without a new array."""
    a = np.full(shape, value, np.bool_ if isinstance(value, bool) else float)
    a.flags.writeable = False
    return a


@dataclass(frozen=True)
class CameraView:
    """What one camera captured in one frame, before it is encoded."""

    camera_id: int
    balls: np.ndarray  # (k, 4) x_mm, y_mm, pixel_x, pixel_y (ground projections)
    robot_team: np.ndarray  # (m,)
    robot_id: np.ndarray  # (m,)
    robots: np.ndarray  # (m, 5) x_mm, y_mm, orientation, pixel_x, pixel_y


def ground_projection(cam: np.ndarray, ball: np.ndarray, ball_radius: float) -> np.ndarray:
    """Where the ray from the camera through the ball centre meets the plane z = ball radius."""
    height = cam[2] - ball[2]
    if height <= 1e-6:
        return ball[:2].copy()
    scale = (cam[2] - ball_radius) / height
    return cam[:2] + (ball[:2] - cam[:2]) * scale


@numba.njit(cache=True)
def _camera_kernel(
    cams,
    robot_xy,
    robot_heading,
    robot_keep,
    noise_xy,
    noise_a,
    ball,
    ball_keep,
    ball_noise,
    ball_present,
    overlap,
    robot_radius,
    robot_height,
    ball_radius,
    ppm,
    img_w,
    img_h,
):
    """What every camera reports: robot rows (x_mm, y_mm, orientation, px, py) and ball rows
    (x_mm, y_mm, px, py), with masks of which are seen. A robot blocks the ball from a camera
    when the line of sight passes through its cylinder below its top; the ball is reported at
    `ground_projection` of that camera."""
    n_cam, n = cams.shape[0], robot_xy.shape[0]
    robots = np.zeros((n_cam, n, 5))
    seen = np.zeros((n_cam, n), np.bool_)
    balls = np.zeros((n_cam, 4))
    ball_seen = np.zeros(n_cam, np.bool_)
    for i in range(n):
        best = 1e18
        for k in range(n_cam):
            d = math.hypot(robot_xy[i, 0] - cams[k, 0], robot_xy[i, 1] - cams[k, 1])
            best = min(best, d)
        for k in range(n_cam):
            d = math.hypot(robot_xy[i, 0] - cams[k, 0], robot_xy[i, 1] - cams[k, 1])
            if d <= best + overlap and robot_keep[i, k]:
                x = robot_xy[i, 0] + noise_xy[k, i, 0]
                y = robot_xy[i, 1] + noise_xy[k, i, 1]
                a = robot_heading[i] + noise_a[k, i]
                seen[k, i] = True
                robots[k, i, 0] = x * 1000.0
                robots[k, i, 1] = y * 1000.0
                robots[k, i, 2] = math.atan2(math.sin(a), math.cos(a))
                robots[k, i, 3] = img_w / 2 + (x - cams[k, 0]) * ppm
                robots[k, i, 4] = img_h / 2 - (y - cams[k, 1]) * ppm
    if ball_present:
        best = 1e18
        for k in range(n_cam):
            best = min(best, math.hypot(ball[0] - cams[k, 0], ball[1] - cams[k, 1]))
        for k in range(n_cam):
            d = math.hypot(ball[0] - cams[k, 0], ball[1] - cams[k, 1])
            if d > best + overlap or not ball_keep[k]:
                continue
            cx, cy, cz = cams[k, 0], cams[k, 1], cams[k, 2]
            # Line of sight camera -> ball through each robot's cylinder.
            dx, dy = ball[0] - cx, ball[1] - cy
            aa = max(dx * dx + dy * dy, 1e-12)
            blocked = False
            for i in range(n):
                fx, fy = cx - robot_xy[i, 0], cy - robot_xy[i, 1]
                b = 2.0 * (fx * dx + fy * dy)
                c = fx * fx + fy * fy - robot_radius * robot_radius
                disc = b * b - 4.0 * aa * c
                if disc <= 0:
                    continue
                sq = math.sqrt(disc)
                t1, t2 = (-b - sq) / (2 * aa), (-b + sq) / (2 * aa)
                t_exit = min(t2, 1.0)
                z_exit = cz + (ball[2] - cz) * t_exit
                if t1 < 1.0 and t2 > 0.0 and z_exit < robot_height and t_exit < 1.0 - 2e-3:
                    blocked = True
                    break
            if blocked:
                continue
            # Ground projection of the ray through the ball (the ball itself when on the carpet).
            height = cz - ball[2]
            scale = (cz - ball_radius) / height if height > 1e-6 else 1.0
            x = cx + dx * scale + ball_noise[k, 0]
            y = cy + dy * scale + ball_noise[k, 1]
            ball_seen[k] = True
            balls[k, 0], balls[k, 1] = x * 1000.0, y * 1000.0
            balls[k, 2] = img_w / 2 + (x - cx) * ppm
            balls[k, 3] = img_h / 2 - (y - cy) * ppm
    return robots, seen, balls, ball_seen


@numba.njit(cache=True)
def _detect_and_encode(
    cams,
    robot_xy,
    robot_heading,
    robot_keep,
    noise_xy,
    noise_a,
    ball,
    ball_keep,
    ball_noise,
    ball_present,
    scalars,
    cam_ids,
    frame_number,
    robot_team,
    robot_id,
):
    """_camera_kernel, then encode_detections, in one call (no arrays in between to box).
    scalars: overlap, robot radius, robot height, ball radius, pixels per m, image width,
    image height, capture time, send time, robot height in mm."""
    robots, seen, balls, ball_seen = _camera_kernel(
        cams,
        robot_xy,
        robot_heading,
        robot_keep,
        noise_xy,
        noise_a,
        ball,
        ball_keep,
        ball_noise,
        ball_present,
        scalars[0],
        scalars[1],
        scalars[2],
        scalars[3],
        scalars[4],
        scalars[5],
        scalars[6],
    )
    return encode_detections(
        cam_ids,
        frame_number,
        scalars[7],
        scalars[8],
        robots,
        seen,
        robot_team,
        robot_id,
        balls,
        ball_seen,
        scalars[9],
    )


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
        self._pending: deque[tuple[float, wrapper_pb2.SSL_WrapperPacket]] = deque()
        self._geometry = field.to_ssl()

    def _visible(self, xy: np.ndarray) -> np.ndarray:
        """(k, cams) bool: which cameras see each point (nearest camera plus the overlap)."""
        dist = np.linalg.norm(xy[:, None, :] - self.cam_pos[None, :, :2], axis=2)
        return dist <= dist.min(axis=1, keepdims=True) + self.realism.camera_overlap

    def _detect(self, ball_pos, ball_present, robot_xy, robot_heading):
        """Every camera's detections of an exact state: noise, losses, occlusion, projection.

        Returns (robots (cams, n, 5), seen (cams, n), balls (cams, 4), ball_seen (cams,)).
        """
        keep, noise_xy, noise_a, ball_keep, ball_noise = self._draws(len(robot_xy))
        r = self.realism
        return _camera_kernel(
            self.cam_pos,
            np.ascontiguousarray(robot_xy, float),
            np.ascontiguousarray(robot_heading, float),
            keep,
            noise_xy,
            noise_a,
            np.ascontiguousarray(ball_pos, float),
            ball_keep,
            ball_noise,
            ball_present,
            r.camera_overlap,
            self.robot_radius,
            self.robot_height,
            self.ball_radius,
            _PIXELS_PER_M,
            float(_IMAGE_W),
            float(_IMAGE_H),
        )

    def _scalars(self, t: float) -> np.ndarray:
        """The scalars of _detect_and_encode for a capture at t."""
        r = self.realism
        return np.array(
            (
                r.camera_overlap,
                self.robot_radius,
                self.robot_height,
                self.ball_radius,
                _PIXELS_PER_M,
                float(_IMAGE_W),
                float(_IMAGE_H),
                t,
                t + r.vision_processing,
                self.robot_height * 1000.0,
            )
        )

    def _draws(self, n: int):
        """This frame's randomness for n robots: robot kept (n, cams), robot noise (cams, n, 2)
        and (cams, n), ball kept (cams,), ball noise (cams, 2)."""
        r, rng = self.realism, self.rng
        n_cam = len(self.cam_ids)
        # Draw the randomness here, with numpy's Generator, so a seed replays the same run.
        keep = (
            rng.random((n, n_cam)) >= r.robot_missing_prob
            if r.robot_missing_prob > 0
            else _constant((n, n_cam), True)
        )
        noise_xy = (
            rng.normal(0.0, r.robot_pos_sigma, (n_cam, n, 2))
            if r.robot_pos_sigma > 0
            else _constant((n_cam, n, 2), 0.0)
        )
        noise_a = (
            rng.normal(0.0, r.robot_angle_sigma, (n_cam, n))
            if r.robot_angle_sigma > 0
            else _constant((n_cam, n), 0.0)
        )
        ball_keep = (
            rng.random(n_cam) >= r.ball_missing_prob
            if r.ball_missing_prob > 0
            else _constant((n_cam,), True)
        )
        ball_noise = (
            rng.normal(0.0, r.ball_pos_sigma, (n_cam, 2))
            if r.ball_pos_sigma > 0
            else _constant((n_cam, 2), 0.0)
        )
        return keep, noise_xy, noise_a, ball_keep, ball_noise

    def capture(
        self,
        ball_pos: np.ndarray,
        ball_present: bool,
        robot_team: np.ndarray,
        robot_id: np.ndarray,
        robot_xy: np.ndarray,
        robot_heading: np.ndarray,
    ) -> list[CameraView]:
        """Every camera's view of an exact state (draws from the Generator like a frame)."""
        robots, seen, balls, ball_seen = self._detect(
            ball_pos, ball_present, robot_xy, robot_heading
        )
        return [
            CameraView(
                int(self.cam_ids[k]),
                balls[k : k + 1] if ball_seen[k] else _NO_BALL,
                robot_team[seen[k]],
                robot_id[seen[k]],
                robots[k][seen[k]],
            )
            for k in range(len(self.cam_ids))
        ]

    def frame(
        self, t: float, ball_pos, ball_present, robot_team, robot_id, robot_xy, robot_heading
    ) -> list[wrapper_pb2.SSL_WrapperPacket]:
        """Capture at t, queue with latency, return the packets due at t (capture order)."""
        self.frame_number += 1
        due_at = t + self.realism.vision_latency
        keep, noise_xy, noise_a, ball_keep, ball_noise = self._draws(len(robot_xy))
        buf, ends = _detect_and_encode(
            self.cam_pos,
            np.ascontiguousarray(robot_xy, float),
            np.ascontiguousarray(robot_heading, float),
            keep,
            noise_xy,
            noise_a,
            np.ascontiguousarray(ball_pos, float),
            ball_keep,
            ball_noise,
            ball_present,
            self._scalars(t),
            self.cam_ids,
            self.frame_number,
            np.ascontiguousarray(robot_team, np.int64),
            np.ascontiguousarray(robot_id, np.int64),
        )
        data, start = buf.tobytes(), 0
        parse, pending = wrapper_pb2.SSL_WrapperPacket.FromString, self._pending
        for end in ends.tolist():
            pending.append((due_at, parse(data[start:end])))
            start = end
        if self.frame_number % self.geometry_every == 1:
            geo = wrapper_pb2.SSL_WrapperPacket()
            geo.geometry.CopyFrom(self._geometry)
            geo.source = wrapper_pb2.SSL_SOURCE_OTHER
            pending.append((due_at, geo))
        due = []
        while pending and pending[0][0] <= t + 1e-9:
            due.append(pending.popleft()[1])
        return due


__all__ = ["CameraView", "VisionEmulator", "ground_projection"]
