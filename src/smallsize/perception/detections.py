"""One camera's detections as arrays (SI units), with bad detections counted and removed.

SSL-Vision's wire format is millimetres and one protobuf object per detection; the filters want
metres and arrays. `decode_detection` does that conversion once, and drops what no filter should
see: non-finite or absurd coordinates, robot ids out of range or missing, low confidence.
The checks run in the one loop that reads the protobuf fields anyway (cheaper than NumPy
masks for a dozen robots).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from smallsize.perception.config import InputConfig
from smallsize.proto import ssl_vision_detection_pb2 as det_pb

YELLOW = 1  # ssl_gc_common.Team
BLUE = 2

_MM = 0.001  # m per mm
_NAN = math.nan
_MAX_ANGLE = 4.0 * math.pi  # an orientation beyond two turns is garbled
_MAX_Z = 20.0  # m: a height above this is garbled


@dataclass(frozen=True, slots=True)
class CameraFrame:
    """The usable detections of one camera at one capture time (vision frame, m, rad)."""

    camera_id: int
    frame_number: int
    t_capture: float  # s, the vision system's clock
    ball_xy: np.ndarray  # (k, 2)
    ball_z: np.ndarray  # (k,) height of the ball centre when the source reports it, else nan
    ball_conf: np.ndarray  # (k,)
    robot_team: np.ndarray  # (m,) YELLOW or BLUE
    robot_id: np.ndarray  # (m,)
    robot_xy: np.ndarray  # (m, 2)
    robot_theta: np.ndarray  # (m,) nan where the detection has no orientation
    robot_conf: np.ndarray  # (m,)


def decode_detection(
    det: det_pb.SSL_DetectionFrame,
    cfg: InputConfig,
    bounds: tuple[float, float],
    counters: Counter[str],
) -> CameraFrame:
    """Convert and validate one SSL_DetectionFrame; count what was dropped in `counters`.

    `bounds` is (half x, half y) of the box (m, centred) outside which a position is absurd.
    """
    bx_max, by_max = bounds[0] / _MM, bounds[1] / _MM  # compare in mm
    min_conf = cfg.min_confidence
    isfinite = math.isfinite

    bxy: list[float] = []
    bz: list[float] = []
    bconf: list[float] = []
    for b in det.balls:
        x, y, c = b.x, b.y, b.confidence
        if not (isfinite(x) and isfinite(y) and isfinite(c)):
            counters["ball_nonfinite"] += 1
            continue
        if abs(x) > bx_max or abs(y) > by_max:
            counters["ball_out_of_bounds"] += 1
            continue
        if c < min_conf:
            counters["ball_low_confidence"] += 1
            continue
        z = _NAN
        if b.HasField("z"):
            z = b.z * _MM
            # a height that is not finite or negative is ignored, not the whole detection
            if not (isfinite(z) and 0.0 <= z < _MAX_Z):
                z = _NAN
        bxy.append(x * _MM)
        bxy.append(y * _MM)
        bz.append(z)
        bconf.append(c)

    team: list[int] = []
    rid: list[int] = []
    rxy: list[float] = []
    rth: list[float] = []
    rconf: list[float] = []
    max_id = cfg.max_robot_id
    for colour, robots in ((YELLOW, det.robots_yellow), (BLUE, det.robots_blue)):
        for r in robots:
            if not r.HasField("robot_id"):
                counters["robot_missing_id"] += 1
                continue
            x, y, c = r.x, r.y, r.confidence
            if not (isfinite(x) and isfinite(y) and isfinite(c)):
                counters["robot_nonfinite"] += 1
                continue
            if abs(x) > bx_max or abs(y) > by_max:
                counters["robot_out_of_bounds"] += 1
                continue
            i = r.robot_id
            if i > max_id:
                counters["robot_id_out_of_range"] += 1
                continue
            if c < min_conf:
                counters["robot_low_confidence"] += 1
                continue
            th = _NAN
            if r.HasField("orientation"):
                th = r.orientation
                # not finite or garbled: the position is still used
                if not (isfinite(th) and abs(th) < _MAX_ANGLE):
                    th = _NAN
            team.append(colour)
            rid.append(i)
            rxy.append(x * _MM)
            rxy.append(y * _MM)
            rth.append(th)
            rconf.append(c)

    if bz:
        ball_xy = np.array(bxy).reshape(-1, 2)
        ball_z, ball_conf = np.array(bz), np.array(bconf)
    else:
        ball_xy, ball_z, ball_conf = _EMPTY2, _EMPTY1, _EMPTY1
    if rid:
        robot_team = np.array(team, dtype=np.int64)
        robot_id = np.array(rid, dtype=np.int64)
        robot_xy = np.array(rxy).reshape(-1, 2)
        robot_theta, robot_conf = np.array(rth), np.array(rconf)
    else:
        robot_team = robot_id = _EMPTY_INT
        robot_xy, robot_theta, robot_conf = _EMPTY2, _EMPTY1, _EMPTY1
    return CameraFrame(
        camera_id=int(det.camera_id),
        frame_number=int(det.frame_number),
        t_capture=float(det.t_capture),
        ball_xy=ball_xy,
        ball_z=ball_z,
        ball_conf=ball_conf,
        robot_team=robot_team,
        robot_id=robot_id,
        robot_xy=robot_xy,
        robot_theta=robot_theta,
        robot_conf=robot_conf,
    )


_EMPTY1 = np.zeros(0)
_EMPTY2 = np.zeros((0, 2))
_EMPTY_INT = np.zeros(0, dtype=np.int64)
for _a in (_EMPTY1, _EMPTY2, _EMPTY_INT):
    _a.setflags(write=False)
