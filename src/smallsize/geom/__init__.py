"""Geometry: angles, 2D vectors, shapes and the field (SI units, our goal at -x)."""

from smallsize.geom.angles import angle_diff, angle_of, normalize_angle
from smallsize.geom.field import BallModel, CameraInfo, ChipModel, FieldGeometry, default_cameras
from smallsize.geom.shapes import Circle, Rect, Segment
from smallsize.geom.vector import cross, dist, dot, norm, perp, rotate, unit, vec

__all__ = [
    "BallModel",
    "CameraInfo",
    "ChipModel",
    "Circle",
    "FieldGeometry",
    "Rect",
    "Segment",
    "angle_diff",
    "angle_of",
    "cross",
    "default_cameras",
    "dist",
    "dot",
    "norm",
    "normalize_angle",
    "perp",
    "rotate",
    "unit",
    "vec",
]
