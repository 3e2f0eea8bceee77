"""Emulated SSL-Vision: per camera and frame an SSL_DetectionFrame, as the real system sends it.

Each camera sees the part of the field nearer to it than to the others, plus an overlap band.
The ball is hidden from a camera when a robot stands in its line of sight; a ball in the air is
reported where that camera's ray through it meets the ground, as SSL-Vision (which assumes the
ball lies on the carpet) reports it. Noise and missed detections follow the realism preset.

Randomness: drawn from the simulator's Generator every frame, in this order: robot misses
(n, cams) uniforms when robots can be missed, the robots' x, y noise (cams, n, 2) and angle
noise (cams, n) as one block of standard normals, ball misses (cams,) uniforms, ball noise
(cams, 2) standard normals; each only when its figure is > 0 (the `perfect` preset draws
nothing). The kernel scales the normals by the preset's sigmas, so the values are those of
`rng.normal(0, sigma, shape)` drawn one after the other (the same stream, in fewer calls).
"""

from __future__ import annotations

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


# Entries of the noise vector of _camera_kernel (a Realism's figures).
POS_SIGMA, ANGLE_SIGMA, BALL_SIGMA, ROBOT_MISS, BALL_MISS = range(5)
_EMPTY = np.zeros(0)
_EMPTY.flags.writeable = False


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
    noise,
    robot_u,
    robot_z,
    ball_u,
    ball_z,
    ball,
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
    `ground_projection` of that camera. noise: sigmas and miss probabilities (POS_SIGMA ...
    BALL_MISS); robot_u, robot_z, ball_u, ball_z: the frame's draws (VisionEmulator._draws),
    empty where that figure is 0."""
    n_cam, n = cams.shape[0], robot_xy.shape[0]
    pos_sigma, angle_sigma, ball_sigma = noise[POS_SIGMA], noise[ANGLE_SIGMA], noise[BALL_SIGMA]
    robot_miss, ball_miss = noise[ROBOT_MISS], noise[BALL_MISS]
    has_xy, has_a = robot_z.shape[0] > 0 and pos_sigma > 0, robot_z.shape[0] > 0 and angle_sigma > 0
    a_off = n_cam * n * 2 if has_xy else 0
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
            if d > best + overlap or (robot_u.shape[0] > 0 and robot_u[i * n_cam + k] < robot_miss):
                continue
            # 0.0 + sigma * z: what rng.normal(0.0, sigma) gives for the standard normal z.
            nx = ny = na = 0.0
            if has_xy:
                nx = 0.0 + pos_sigma * robot_z[(k * n + i) * 2]
                ny = 0.0 + pos_sigma * robot_z[(k * n + i) * 2 + 1]
            if has_a:
                na = 0.0 + angle_sigma * robot_z[a_off + k * n + i]
            x, y, a = robot_xy[i, 0] + nx, robot_xy[i, 1] + ny, robot_heading[i] + na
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
            if d > best + overlap or (ball_u.shape[0] > 0 and ball_u[k] < ball_miss):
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
            nx = ny = 0.0
            if ball_z.shape[0] > 0 and ball_sigma > 0:
                nx, ny = 0.0 + ball_sigma * ball_z[2 * k], 0.0 + ball_sigma * ball_z[2 * k + 1]
            x = cx + dx * scale + nx
            y = cy + dy * scale + ny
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
    noise,
    robot_u,
    robot_z,
    ball_u,
    ball_z,
    ball,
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
        noise,
        robot_u,
        robot_z,
        ball_u,
        ball_z,
        ball,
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
        # The kernels' noise vector and scalars, rebuilt when the realism or a size changes.
        self._consts_key: tuple | None = None
        self._noise = np.zeros(5)
        self._scalar_row = np.zeros(10)
        self._random = False  # does this realism draw anything

    def _visible(self, xy: np.ndarray) -> np.ndarray:
        """(k, cams) bool: which cameras see each point (nearest camera plus the overlap)."""
        dist = np.linalg.norm(xy[:, None, :] - self.cam_pos[None, :, :2], axis=2)
        return dist <= dist.min(axis=1, keepdims=True) + self.realism.camera_overlap

    def _detect(self, ball_pos, ball_present, robot_xy, robot_heading):
        """Every camera's detections of an exact state: noise, losses, occlusion, projection.

        Returns (robots (cams, n, 5), seen (cams, n), balls (cams, 4), ball_seen (cams,)).
        """
        self._constants()
        r = self.realism
        return _camera_kernel(
            self.cam_pos,
            np.ascontiguousarray(robot_xy, float),
            np.ascontiguousarray(robot_heading, float),
            self._noise,
            *self._draws(len(robot_xy)),
            np.ascontiguousarray(ball_pos, float),
            ball_present,
            r.camera_overlap,
            self.robot_radius,
            self.robot_height,
            self.ball_radius,
            _PIXELS_PER_M,
            float(_IMAGE_W),
            float(_IMAGE_H),
        )

    def _constants(self) -> None:
        """Refresh the noise vector and the fixed scalars when the realism or a size changed."""
        r = self.realism
        key = (r, self.robot_radius, self.robot_height, self.ball_radius)
        if key == self._consts_key:
            return
        noise = np.zeros(5)
        noise[POS_SIGMA], noise[ANGLE_SIGMA] = r.robot_pos_sigma, r.robot_angle_sigma
        noise[BALL_SIGMA] = r.ball_pos_sigma
        noise[ROBOT_MISS], noise[BALL_MISS] = r.robot_missing_prob, r.ball_missing_prob
        self._noise, self._random = noise, bool(np.any(noise > 0))
        self._scalar_row = np.array(
            (
                r.camera_overlap,
                self.robot_radius,
                self.robot_height,
                self.ball_radius,
                _PIXELS_PER_M,
                float(_IMAGE_W),
                float(_IMAGE_H),
                0.0,  # capture time, set per frame
                0.0,  # send time, set per frame
                self.robot_height * 1000.0,
            )
        )
        self._consts_key = key

    def _draws(self, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """This frame's randomness for n robots (see the module's doc): robot miss uniforms
        (n * cams), robot normals (x, y block then angle block), ball miss uniforms (cams,),
        ball normals (cams * 2); empty where that figure is 0."""
        r, rng = self.realism, self.rng
        if not self._random:
            return _EMPTY, _EMPTY, _EMPTY, _EMPTY
        n_cam = len(self.cam_ids)
        robot_u = rng.random(n * n_cam) if r.robot_missing_prob > 0 else _EMPTY
        count = (n_cam * n * 2 if r.robot_pos_sigma > 0 else 0) + (
            n_cam * n if r.robot_angle_sigma > 0 else 0
        )
        robot_z = rng.standard_normal(count) if count else _EMPTY
        ball_u = rng.random(n_cam) if r.ball_missing_prob > 0 else _EMPTY
        ball_z = rng.standard_normal(2 * n_cam) if r.ball_pos_sigma > 0 else _EMPTY
        return robot_u, robot_z, ball_u, ball_z

    def _scalars(self, t: float) -> np.ndarray:
        """The scalars of _detect_and_encode for a capture at t (a reused array)."""
        self._constants()
        row = self._scalar_row
        row[7], row[8] = t, t + self.realism.vision_processing
        return row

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
        scalars = self._scalars(t)
        buf, ends = _detect_and_encode(
            self.cam_pos,
            np.ascontiguousarray(robot_xy, float),
            np.ascontiguousarray(robot_heading, float),
            self._noise,
            *self._draws(len(robot_xy)),
            np.ascontiguousarray(ball_pos, float),
            ball_present,
            scalars,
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
